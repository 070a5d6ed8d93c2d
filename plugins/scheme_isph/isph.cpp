#include "isph.hpp"

#include <cmath>
#include <limits>

#include "talus/halo.hpp"
#include "talus/sph.hpp"

namespace talus::scheme {

void Isph::setup(SchemeContext& c) {
  c_ = &c;
  const Params& sph = c.block("sph");
  const Params& time = c.block("time");
  const Params& stress = c.block("stress");
  const Params& projection = c.block("projection");
  geometry_.emplace(isph::Geometry::Options::parse(sph), c.kernel);
  stress_.emplace(isph::Stress::Options::parse(stress), c.rheology, c.boundary);
  time_step_.emplace(isph::TimeStep::Options::parse(time, stress));
  const auto viscous = isph::ViscousStep::Options::parse(stress, sph);
  if (viscous.implicit && !c.rheology.stress_is_viscous() && viscous.remainder != isph::ViscousStep::Remainder::explicit_)
    stress.fail("remainder", "rheology '" + c.rheology.name() + "' carries a stress state (tau is not eta gamma_dot): "
                "stress.integration = implicit with stress.remainder = " + stress.string("remainder") +
                " would replace it by a viscosity; use stress.integration = explicit, or stress.remainder = explicit "
                "(eta is then the law's damping viscosity, solved implicitly)");
  viscous_.emplace(viscous, viscous.implicit ? c.make_solver(viscous.solver_tolerance) : nullptr, *stress_);
  predictor_.emplace(*viscous_, *stress_, c.body_force);
  projection_.emplace(isph::Projection::Options::parse(projection, sph, stress), c.boundary, c.pressure_solver);
  corrector_.emplace(isph::Corrector::Options::parse(sph));
  density_correction_.emplace(isph::DensityCorrection::Options::parse(projection, sph), *projection_,
                              c.pressure_solver);
  if (density_correction_->enabled() && projection_->options().source != isph::Projection::Source::divergence)
    projection.fail("density_correction", "projection.density_correction = position corrects the density by moving "
                    "particles; it needs projection.source = divergence (got '" + projection.string("source") +
                    "', which corrects it by a pressure already)");
  if (halo::distributed(c.state)) {  // what a distributed run does not do (yet): refused before any particle exists
    if (density_correction_->enabled())
      projection.fail("density_correction", "projection.density_correction = position is not available in a "
                      "distributed run (mpirun with more than one process); run it on one process");
    if (projection_->options().complementarity)
      projection.fail("no_tension_method", "projection.no_tension_method = complementarity is not available in a "
                      "distributed run (mpirun with more than one process); use clamp, or one process");
  }
  if (density_correction_->enabled() && c.boundary.pressure_in_ppe())
    projection.fail("density_correction", "projection.density_correction = position needs walls outside the "
                    "pressure equation (boundary.pressure other than ppe)");
}

void Isph::start() {
  geometry_->setup(c_->state, d_);
  c_->shifting.setup(c_->state, c_->kernel);
}

/// One ISPH step (He & Liang, eqs. 11-24). halo::refresh: in a distributed run the ghosts take their owners' values
/// after each stage whose results neighbours read (nothing on one process).
void Isph::advance() {
  State& s = c_->state;
  StageTimes& t = c_->times;
  update_particle_set(s);                          // gates removed, release stages added (boundary, scene)
  geometry_->update_neighbours(s, d_, t);          // Verlet list, cell order, matrix pattern, ghosts
  halo::refresh(s);
  stress_->mark_participants(s, d_);               // who enters the shear sums, with which velocity
  geometry_->refresh(s, d_.shear_use, t);          // kernel at x^n, corrected gradients (eqs. 7-8)
  stress_->strain_rate(s, d_, t);                  // eq. 23
  halo::refresh(s);
  stress_->stress(s, d_, t);                       // eqs. 1-4 (rheology plug-in)
  halo::refresh(s);
  const Real dt = s.dt = time_step_->select(s, c_->rheology, c_->end_time);  // CFL, viscous, body force
  predictor_->predict(s, d_, dt, t);               // eqs. 11-14, implicit viscous step, body forces
  halo::refresh(s);
  geometry_->refresh(s, {}, t);                    // kernel and correction at x*
  detect_free_surface(s);                          // summation density, eq. 24 (free-surface plug-in)
  halo::refresh(s);
  project(dt);                                     // eqs. 17-19: assembly, solve, no tension
  corrector_->correct(s, d_, dt, t);               // eqs. 15-16, 20-21
  density_correction_->apply(s, d_, dt, t);        // optional: projection.density_correction = position
  halo::refresh(s);
  shift(s, dt);                                    // shifting plug-in
  c_->boundary.constrain(s);                       // e.g. dummy_particles' penetration = clamp
  halo::refresh(s);
  time_step_->observe(s);                          // the step's largest acceleration, for the next step
  s.time += dt;
  ++s.step;
}

void Isph::update_particle_set(State& s) {
  bool changed = c_->boundary.update(s);
  changed = c_->scene.update(s) || changed;  // distributed: this process's particles, ghosts included
  if (halo::distributed(s)) changed = halo::max(s, changed ? 1.0 : 0.0) > 0.0;  // all processes rebuild, or none
  if (changed) particles_changed(), time_step_->restart();  // rows may mean other particles; a new free surface
}

void Isph::detect_free_surface(State& s) {
  auto t = c_->times.time("free_surface");
  sph::summation_density(s, c_->kernel.value_at_zero(s.h));
  c_->free_surface.detect(s);
}

void Isph::project(Real dt) {
  projection_->assemble(c_->state, d_, dt, c_->times);
  projection_->solve(c_->state, d_, c_->times);
}

void Isph::shift(State& s, Real dt) {
  auto t = c_->times.time("shifting");
  const std::span<const Real> wall_dp = d_.per_pair_walls ? std::span<const Real>(d_.wall_dp) : std::span<const Real>();
  c_->shifting.shift(s, ShiftInput{dt, d_.support, d_.shear_use, wall_dp});
}

// ------------------------------------------------------------------------------------------------ diagnostics
namespace {
/// Material area sum_a m_a / rho*_a [m^2 per m] and the mean and largest relative summation-density error
/// (rho*_a - rho_ref) / rho_ref over the material off the free surface, rho* the summation density at the last
/// step's intermediate positions (before the first step: the scene's density).
struct DensityStats {
  double area = 0, mean_error = 0, max_error = 0;
};
DensityStats density_stats(const State& s, Real rho_ref) {
  const auto& ps = s.particles;
  DensityStats d;
  double n = 0;
  d.max_error = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < ps.owned(); ++i) {
    if (!is_material(ps.kind[i]) || !(ps.rho_sum[i] > 0)) continue;
    d.area += ps.m[i] / ps.rho_sum[i];
    if (ps.free_surface[i]) continue;
    const double e = (ps.rho_sum[i] - rho_ref) / rho_ref;
    d.mean_error += e, d.max_error = std::max(d.max_error, e), ++n;
  }
  d.area = halo::sum(s, d.area), d.mean_error = halo::sum(s, d.mean_error), n = halo::sum(s, n);
  d.max_error = halo::max(s, d.max_error);
  if (n > 0) d.mean_error /= n;
  else d.max_error = 0.0;
  return d;
}
double finite_or_zero(Real v) { return std::isfinite(v) ? v : 0.0; }
}  // namespace

void Isph::diagnostic_columns(std::vector<std::string>& c) const {
  for (const char* k : {"ppe_iterations", "ppe_residual", "dt_cfl", "dt_viscous", "dt_force", "material_area",
                        "density_error_mean", "density_error_max"})
    c.push_back(k);
  if (projection_->options().complementarity) c.push_back("no_tension_active");
}

void Isph::diagnostic_values(std::vector<double>& v) const {
  const DensityStats d = density_stats(c_->state, d_.rho_ref);
  for (double x : {static_cast<double>(d_.last_iterations), d_.last_residual, finite_or_zero(time_step_->dt_cfl),
                   finite_or_zero(time_step_->dt_viscous), finite_or_zero(time_step_->dt_force), d.area,
                   d.mean_error, d.max_error})
    v.push_back(x);
  if (projection_->options().complementarity) v.push_back(static_cast<double>(projection_->last_active));
}

void Isph::report(Report& r) const {
  using ull = unsigned long long;
  r.set("pressure_solver.solves", ull(d_.ppe_solves));
  r.set("pressure_solver.mean_iterations", d_.ppe_solves ? double(d_.ppe_iterations_total) / d_.ppe_solves : 0.0);
  r.set("pressure_solver.max_iterations", static_cast<long long>(d_.ppe_iterations_max));
  r.set("pressure_solver.not_converged", ull(d_.ppe_nonconverged));
  r.set("pressure_solver.worst_residual", d_.worst_residual);
  const auto& dc = *density_correction_;
  if (dc.enabled()) {
    r.set("pressure_solver.density_correction.solves", ull(dc.solves));
    r.set("pressure_solver.density_correction.mean_iterations", dc.solves ? double(dc.iterations) / dc.solves : 0.0);
    r.set("pressure_solver.density_correction.capped_displacements", ull(dc.capped));
    r.set("pressure_solver.density_correction.largest_displacement_dx", dc.largest_dx);
  }
  const auto& pr = *projection_;
  if (pr.options().complementarity) {
    r.set("pressure_solver.no_tension_active_set.extra_solves", ull(pr.complementarity_solves));
    r.set("pressure_solver.no_tension_active_set.steps_unfinished", ull(pr.complementarity_unfinished));
    r.set("pressure_solver.no_tension_active_set.largest_set", ull(pr.complementarity_active_max));
  }
  const DensityStats d = density_stats(c_->state, d_.rho_ref);
  r.set("density.reference", d_.rho_ref);
  r.set("density.material_area", d.area);
  r.set("density.error_mean", d.mean_error);
  r.set("density.error_max", d.max_error);
  r.set("neighbour_rebuilds", ull(d_.rebuilds));
  const auto& vs = *viscous_;
  if (vs.options().implicit) {
    r.set("implicit_stress.solves", ull(vs.solves));
    r.set("implicit_stress.mean_iterations", vs.solves ? double(vs.iterations) / vs.solves : 0.0);
    r.set("implicit_stress.not_converged", ull(vs.nonconverged));
  }
  for (const auto& [limit, count] : time_step_->counts) r.set("time_step.binding_limit_counts." + limit, ull(count));
  r.set("wall_time.stages.preconditioner_setup", d_.solver_setup_s);
  r.set("wall_time.stages.solver_iterations", d_.solver_solve_s);
}

void Isph::save(CheckpointWriter& w) const {
  w.put("isph.rebuilds", d_.rebuilds), w.put("isph.need_rebuild", d_.need_rebuild), w.put("isph.ordering", d_.ordering);
  w.put("isph.values", d_.values), w.put("isph.per_pair_walls", d_.per_pair_walls);
  w.put("isph.ppe", std::vector<double>{double(d_.ppe_solves), double(d_.ppe_nonconverged),
                                        double(d_.ppe_iterations_total), double(d_.ppe_iterations_max),
                                        double(d_.last_iterations), d_.last_residual, d_.worst_residual,
                                        d_.solver_setup_s, d_.solver_solve_s});
  geometry_->save(w);
  const auto& ts = *time_step_;
  w.put("time_step.last",
        std::vector<double>{ts.dt_cfl, ts.dt_viscous, ts.dt_force, ts.dt_rheology, ts.acceleration, ts.last_dt});
  w.put("time_step.limit", ts.limit);
  std::vector<std::string> limits;
  std::vector<std::uint64_t> counts;
  for (const auto& [k, v] : ts.counts) limits.push_back(k), counts.push_back(v);
  w.put("time_step.limits", limits), w.put("time_step.counts", counts);
  w.put("viscous.stats", std::vector<double>{double(viscous_->solves), double(viscous_->nonconverged),
                                             double(viscous_->iterations)});
  const auto& pr = *projection_;
  w.put("projection.stats", std::vector<std::uint64_t>{pr.complementarity_solves, pr.complementarity_unfinished,
                                                       pr.complementarity_active_max, pr.last_active});
  const auto& dc = *density_correction_;
  w.put("density_correction.stats", std::vector<double>{double(dc.solves), double(dc.iterations), double(dc.capped),
                                                         dc.largest_dx});
}

void Isph::load(CheckpointReader& r) {
  r.get("isph.rebuilds", d_.rebuilds), r.get("isph.need_rebuild", d_.need_rebuild), r.get("isph.ordering", d_.ordering);
  r.get("isph.values", d_.values), r.get("isph.per_pair_walls", d_.per_pair_walls);
  const auto ppe = r.get<std::vector<double>>("isph.ppe");
  if (ppe.size() != 9) throw CheckpointError("checkpoint: isph.ppe has the wrong size");
  d_.ppe_solves = std::size_t(ppe[0]), d_.ppe_nonconverged = std::size_t(ppe[1]);
  d_.ppe_iterations_total = static_cast<long long>(ppe[2]), d_.ppe_iterations_max = int(ppe[3]);
  d_.last_iterations = int(ppe[4]), d_.last_residual = ppe[5], d_.worst_residual = ppe[6];
  d_.solver_setup_s = ppe[7], d_.solver_solve_s = ppe[8];
  geometry_->load(r, c_->state, d_);
  auto& ts = *time_step_;
  const auto last = r.get<std::vector<double>>("time_step.last");
  if (last.size() != 6) throw CheckpointError("checkpoint: time_step.last has the wrong size");
  ts.dt_cfl = last[0], ts.dt_viscous = last[1], ts.dt_force = last[2], ts.dt_rheology = last[3];
  ts.acceleration = last[4], ts.last_dt = last[5];
  r.get("time_step.limit", ts.limit);
  const auto limits = r.get<std::vector<std::string>>("time_step.limits");
  const auto counts = r.get<std::vector<std::uint64_t>>("time_step.counts");
  ts.counts.clear();
  for (std::size_t i = 0; i < limits.size() && i < counts.size(); ++i) ts.counts[limits[i]] = counts[i];
  const auto vs = r.get<std::vector<double>>("viscous.stats");
  viscous_->solves = std::size_t(vs.at(0)), viscous_->nonconverged = std::size_t(vs.at(1));
  viscous_->iterations = static_cast<long long>(vs.at(2));
  const auto ps = r.get<std::vector<std::uint64_t>>("projection.stats");
  auto& pr = *projection_;
  pr.complementarity_solves = ps.at(0), pr.complementarity_unfinished = ps.at(1);
  pr.complementarity_active_max = ps.at(2), pr.last_active = ps.at(3);
  const auto dc = r.get<std::vector<double>>("density_correction.stats");
  density_correction_->solves = std::size_t(dc.at(0)), density_correction_->iterations = std::size_t(dc.at(1));
  density_correction_->capped = std::size_t(dc.at(2)), density_correction_->largest_dx = dc.at(3);
}

double Isph::density_error_mean() const { return density_stats(c_->state, d_.rho_ref).mean_error; }

std::string Isph::progress() const {
  return "limit " + time_step_->limit + ", ppe " + std::to_string(d_.last_iterations) + " it";
}

}  // namespace talus::scheme
