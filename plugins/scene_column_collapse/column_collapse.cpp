#include "column_collapse.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <numbers>
#include <sstream>

#include "talus/geometry.hpp"
#include "talus/halo.hpp"
#include "talus/output.hpp"

namespace talus::scenes {

void ColumnCollapse::declare(ParamDecl& d) {
  d.section("column", "the granular column",
            [](ParamDecl& c) {
              c.real("width", 0.083, "m", Range::positive(), "initial width d_i (half-width for symmetric release)")
                  .real("height", 0.1663, "m", Range::positive(), "initial height h_i (aspect ratio a = h_i/d_i)");
            })
      .choice("release", "unidirectional", {"unidirectional", "symmetric"},
              "unidirectional: back wall at x = 0, gate at d_i; symmetric: the column [-d_i, d_i] released at both sides "
              "(run as its half x >= 0 unless symmetric_domain: full)")
      .choice("symmetric_domain", "half", {"half", "full"},
              "release: symmetric only. half: only x >= 0 is simulated, with a free-slip symmetry plane at the centre "
              "line x = 0 (mirror symmetry: no normal velocity, no shear stress, also on a no-slip bed); full: both "
              "sides, x in [-d_i, d_i] released by two gates. Runout, height and profile are those of the side x >= 0 "
              "either way; particle counts and mass are those simulated (half: one side)")
      .reals("release_schedule", {}, "-", Range::positive(),
             "aspect ratios of the successive parts (each added on the deposit at rest); empty = one sudden release "
             "of column.height; when given, column.height is not used and a = the sum")
      .section("bed", "the bed",
               [](ParamDecl& b) {
                 b.real("angle", 0.0, "deg", Range::closed_open(0.0, 60.0), "bed inclination theta")
                     .real("length", 0.0, "m", Range::non_negative(),
                           "bed length beyond the gate; 0 = sized from the expected runout");
               })
      .integer("resolution", 64, Range::closed(4, 100000), "particles across the column width d_i")
      .integer("particles", 0, Range::closed(0, 1e8),
               "target number of material particles (overrides resolution when > 0; lattice rounding applies)")
      .real("density", 1600.0, "kg/m^3", Range::positive(), "bulk density of the granular material")
      .real("gravity", 9.81, "m/s^2", Range::positive(), "gravitational acceleration")
      .section("rest", "stop criterion",
               [](ParamDecl& r) {
                 r.real("kinetic_energy_fraction", 1e-4, "-", Range::open(0.0, 1.0),
                        "at rest when kinetic energy < this fraction of the current potential energy...")
                     .real("duration", 0.1, "s", Range::non_negative(), "...for this long")
                     .real("minimum_time", 0.05, "s", Range::non_negative(), "never at rest before this time after a stage started");
               })
      .real("end_time", 3.0, "s", Range::positive(), "time limit")
      .real("gate_lift_speed", 0.0, "m/s", Range::non_negative(),
            "0: the gate is removed at t = 0 (the paper's sudden release); > 0: it is lifted (along the wall, away "
            "from the bed) from t = 0 at this speed and removed once its lower end is above the first part of the "
            "column")
      .real("perturbation", 0.0, "-", Range::closed(0.0, 0.25),
            "random displacement of the first part's particles at t = 0, uniform in [-perturbation, perturbation] dx "
            "per axis, drawn with `seed`: another realisation of the same column (the spread of a result over "
            "realisations is its run-to-run scatter, docs/validation.md). 0 = the regular lattice")
      .integer("seed", 1, Range::closed(0, 4294967295.0), "seed of the perturbation's random numbers (std::mt19937_64)")
      .choice("gate_surface", "smooth", {"smooth", "as_walls"},
              "a lifted gate: smooth slides past the material without shear stress; as_walls takes the boundary's "
              "condition for the wall named gate (slip: rough_bed makes it Coulomb; boundary.walls.gate: no_slip a "
              "fully rough plate, which drags the column's edge up with it)");
}

ColumnCollapse::ColumnCollapse(const Params& p)
    : d_i_(p.real("column.width")),
      h_i_(p.real("column.height")),
      theta_(p.real("bed.angle") * std::numbers::pi / 180.0),
      bed_length_(p.real("bed.length")),
      rho_(p.real("density")),
      g_(p.real("gravity")),
      end_time_(p.real("end_time")),
      lift_(p.real("gate_lift_speed")),
      ke_fraction_(p.real("rest.kinetic_energy_fraction")),
      rest_duration_(p.real("rest.duration")),
      resolution_(p.integer("resolution")),
      particles_(p.integer("particles")),
      symmetric_(p.string("release") == "symmetric"),
      full_width_(symmetric_ && p.string("symmetric_domain") == "full") {
  min_time_ = p.real("rest.minimum_time");
  perturbation_ = p.real("perturbation");
  seed_ = static_cast<std::uint64_t>(p.integer("seed"));
  smooth_gate_ = p.string("gate_surface") == "smooth";
  for (double a : p.reals("release_schedule")) schedule_.push_back(a);
  if (schedule_.empty()) schedule_.push_back(h_i_ / d_i_);
  Real total = 0;
  for (Real a : schedule_) total += a;
  a_total_ = total;
  h_i_ = total * d_i_;
}

Real ColumnCollapse::slow_release_runout(Real a, Real theta_s) {
  const Real t = std::tan(theta_s);
  if (!(t > 0)) return std::numeric_limits<Real>::quiet_NaN();
  return a >= 0.5 * t ? std::sqrt(2.0 * a / t) - 1.0 : a / (2.0 * t);
}

long ColumnCollapse::rows_of(Real a, Real dx) const { return std::max<long>(1, std::lround(a * d_i_ / dx)); }

// Rows of part k of the schedule by cumulative rounding: parts 0..k together hold round(sum a_j d_i / dx) rows, so
// the released total is the specified total to the nearest row however many parts it is cut into (rounding each
// part on its own lost 3 of 78 rows for the ten-step release of Table 2 at 26 across).
long ColumnCollapse::part_rows(std::size_t k, Real dx) const {
  Real before = 0;
  for (std::size_t j = 0; j < k; ++j) before += schedule_[j];
  const long r0 = std::lround(before * d_i_ / dx), r1 = std::lround((before + schedule_[k]) * d_i_ / dx);
  return std::max<long>(1, r1 - r0);
}

Real ColumnCollapse::lube_runout(Real a) {
  if (a <= 1.8) return 1.2 * a;
  if (a >= 2.8) return 1.9 * std::cbrt(a * a);
  return std::max(1.2 * a, 1.9 * std::cbrt(a * a));
}

std::pair<Real, Real> ColumnCollapse::lube_band(Real a) {
  if (a <= 1.8 || a >= 2.8) return {0.85 * lube_runout(a), 1.15 * lube_runout(a)};
  return {0.85 * 1.2 * a, 1.15 * 1.9 * std::cbrt(a * a)};
}

void ColumnCollapse::build(State& s, std::vector<WallSegment>& walls) {
  const Real a = a_total_;  // the schedule's total
  long nx = resolution_;
  if (particles_ > 0) nx = std::max<long>(4, std::lround(std::sqrt(static_cast<Real>(particles_) / a)));
  s.dx = d_i_ / static_cast<Real>(nx);
  columns_ = full_width_ ? 2 * nx : nx;
  const long ny = part_rows(0, s.dx);
  s.rho0 = rho_;
  s.gravity = g_ * Vec(std::sin(theta_), -std::cos(theta_));
  const Real H = ny * s.dx;
  if (halo::distributed(s) && schedule_.size() > 1)
    throw RunError("scene.release_schedule with " + std::to_string(schedule_.size()) + " parts adds particles during "
                   "the run, which a distributed run (mpirun with more than one process) does not do; run it on one "
                   "process");
  // room for the whole schedule: every part's rows plus one spacing of placement gap each
  Real H_total = H;
  if (schedule_.size() > 1) {
    H_total = 0;
    for (std::size_t k = 0; k < schedule_.size(); ++k) H_total += (part_rows(k, s.dx) + 1) * s.dx;
  }
  const Real x0 = full_width_ ? -d_i_ : 0.0;
  const std::size_t n0 = geometry::fill_rectangle(s.particles, Vec(x0, 0), Vec(d_i_, H), s.dx, rho_);
  for (std::size_t i = 0; i < s.particles.size(); ++i) {
    const Real y = s.particles.x[i][1];
    s.particles.p[i] = rho_ * g_ * std::cos(theta_) * std::max(0.0, H - 0.5 * s.dx - y);
  }
  if (perturbation_ > 0) {
    // inside the column by at least (0.5 - perturbation) dx: no particle crosses the gate, the bed or the back wall
    geometry::perturb(s.particles, 0, n0, perturbation_ * s.dx, seed_);
  }
  pe0_ = potential(s);
  Stage st;
  st.aspect_ratio = schedule_[0];
  st.start_time = 0;
  st.particles = n0;
  stages_.push_back(st);
  // detached groups (gap wider than the kernel support) of at most 0.5% of the column each are not the front; the
  // column is the whole width's (2 nx lattice columns when symmetric), so that a half-domain run takes its front
  // exactly as the full-width run does on its side x >= 0
  const long width_columns = symmetric_ ? 2 * nx : nx;
  strays_ = std::max<std::size_t>(3, static_cast<std::size_t>(width_columns * rows_of(a, s.dx)) / 200);
  // Bed length from the expected runout: twice the Lube law on a horizontal bed, more on slopes (the flow
  // accelerates where tan(theta) approaches the friction), at least 2 d_i. A front reaching the end stops the run.
  if (bed_length_ <= 0) {
    const Real slope_factor = 1.0 + 4.0 * std::tan(theta_);
    bed_length_ = std::max(2.0 * d_i_, 2.0 * lube_runout(a) * d_i_ * slope_factor + 4 * s.dx);
  }
  bed_length_ = std::ceil(bed_length_ / s.dx) * s.dx;
  x_gate_ = d_i_;
  x_end_ = d_i_ + bed_length_;
  x_origin_ = 0.0;
  const Real top = 1.2 * std::max(H, H_total);
  // a lifted gate: its lower end clears the first part (height H) after (H + dx) / lift; it rises that far
  gate_removal_ = lift_ > 0 ? (H + s.dx) / lift_ : 0.0;
  const Vec gate_velocity = lift_ > 0 ? Vec(0, lift_) : Vec(Vec::Zero());
  const Real rise = lift_ > 0 ? H + s.dx : 0.0;
  const Real left = full_width_ ? -x_end_ : 0.0;
  walls.push_back({"bed", Vec(left, 0), Vec(x_end_, 0), Vec(0, -1)});
  if (full_width_) {
    walls.push_back({"gate_left", Vec(-d_i_, 0), Vec(-d_i_, top), Vec(-1, 0), true, gate_removal_, gate_velocity});
    walls.back().free_slip = lift_ > 0 && smooth_gate_;
  } else if (symmetric_) {
    // the centre line of the symmetric column: a mirror plane, free-slip even on a no-slip bed
    WallSegment centre{"symmetry_plane", Vec(0, 0), Vec(0, top), Vec(-1, 0)};
    centre.symmetry = true;
    walls.push_back(centre);
  } else {
    walls.push_back({"back_wall", Vec(0, 0), Vec(0, top), Vec(-1, 0)});
  }
  walls.push_back({"gate", Vec(d_i_, 0), Vec(d_i_, top), Vec(1, 0), true, gate_removal_, gate_velocity});
  walls.back().free_slip = lift_ > 0 && smooth_gate_;
  const Real margin = 0.2 * std::max(H, H_total) + 10 * s.dx;
  s.domain.lower = Vec(left - margin, -margin);
  s.domain.upper = Vec(x_end_ + margin, top + rise + margin);
}

std::size_t ColumnCollapse::add_part(State& s, long rows) {
  auto& ps = s.particles;
  const std::size_t n_old = ps.size();
  const Real dx = s.dx, x0 = full_width_ ? -d_i_ : 0.0;
  // base of each lattice column: one spacing above the highest particle within a horizontal distance dx of its centre
  std::vector<Real> base(columns_, 0.5 * dx);
  for (std::size_t i = 0; i < n_old; ++i) {
    if (!is_material(ps.kind[i])) continue;  // the walls are checked below, they do not raise the base
    const Real xi = ps.x[i][0], yi = ps.x[i][1];
    const long c_lo = std::max<long>(0, static_cast<long>(std::floor((xi - dx - x0) / dx - 0.5)));
    const long c_hi = std::min<long>(columns_ - 1, static_cast<long>(std::ceil((xi + dx - x0) / dx - 0.5)));
    for (long c = c_lo; c <= c_hi; ++c) {
      const Real xc = x0 + (c + 0.5) * dx;
      if (std::abs(xi - xc) < dx) base[c] = std::max(base[c], yi + dx);
    }
  }
  const Real pg = rho_ * g_ * std::cos(theta_);
  for (long c = 0; c < columns_; ++c)
    for (long j = 0; j < rows; ++j) {
      const std::size_t k = ps.add(Vec(x0 + (c + 0.5) * dx, base[c] + j * dx), Vec::Zero(), rho_ * dx * dx, rho_,
                                   Kind::material);
      ps.p[k] = pg * static_cast<Real>(rows - 1 - j) * dx;
    }
  // the smallest distance between a new particle and any existing one (a check of the placement; O(new x old))
  Real d2min = std::numeric_limits<Real>::infinity();
  for (std::size_t k = n_old; k < ps.size(); ++k)
    for (std::size_t i = 0; i < n_old; ++i) d2min = std::min(d2min, (ps.x[k] - ps.x[i]).squaredNorm());
  min_spacing_ = std::min(min_spacing_, std::sqrt(d2min) / dx);
  return ps.size() - n_old;
}

bool ColumnCollapse::update(State& s) {
  if (!pending_) return false;
  pending_ = false;
  Stage st;
  st.aspect_ratio = schedule_[stages_.size()];
  st.start_time = s.time;
  st.particles = add_part(s, part_rows(stages_.size(), s.dx));
  stages_.push_back(st);
  pe0_ = potential(s);
  rest_since_ = -1;
  return true;
}

Real ColumnCollapse::potential(const State& s) const {
  Real pe = 0;
  for (std::size_t i = 0; i < s.particles.size(); ++i)
    if (is_material(s.particles.kind[i])) pe += s.particles.m[i] * g_ * std::cos(theta_) * s.particles.x[i][1];
  return pe;
}

Real ColumnCollapse::kinetic(const State& s) const {
  Real ke = 0;
  for (std::size_t i = 0; i < s.particles.size(); ++i)
    if (is_material(s.particles.kind[i])) ke += 0.5 * s.particles.m[i] * s.particles.v[i].squaredNorm();
  return ke;
}

Real ColumnCollapse::rear_position(const State& s, std::size_t strays) const {
  if (strays == 0) {
    Real m = std::numeric_limits<Real>::quiet_NaN();
    for (std::size_t i = 0; i < s.particles.size(); ++i)
      if (is_material(s.particles.kind[i]) && !(s.particles.x[i][0] >= m)) m = s.particles.x[i][0];
    return m;
  }
  // the front of the material mirrored at x = 0, by the very rule of the right side (geometry::front_position)
  State mirror;
  mirror.dx = s.dx;
  mirror.h = s.h;
  for (std::size_t i = 0; i < s.particles.size(); ++i)
    if (is_material(s.particles.kind[i]))
      mirror.particles.add(Vec(-s.particles.x[i][0], s.particles.x[i][1]), Vec::Zero(), 0.0, 0.0, Kind::material);
  return -geometry::front_position(mirror, 0, strays);
}

void ColumnCollapse::diagnostics(const State& s, Columns& c) {
  const Real front = geometry::front_position(s, 0, strays_);
  c.emplace_back("front_position", front);
  c.emplace_back("runout", front - x_gate_);
  c.emplace_back("kinetic_energy_ratio", kinetic(s) / pe0_);
  c.emplace_back("stage", static_cast<double>(stages_.size()));
  // the highest material particle's top (bed-normal height + dx/2): the column's height while it collapses
  Real top = 0;
  for (std::size_t i = 0; i < s.particles.size(); ++i)
    if (is_material(s.particles.kind[i])) top = std::max(top, s.particles.x[i][1] + 0.5 * s.dx);
  c.emplace_back("top_height", top);
}

bool ColumnCollapse::finished(const State& s, std::string& why) {
  for (std::size_t i = 0; i < s.particles.size(); ++i)
    if (is_material(s.particles.kind[i])) min_x_ = std::min(min_x_, s.particles.x[i][0]);
  const Real front = geometry::front_position(s, 0, strays_);
  if (front > x_end_ - 3 * s.dx) {
    std::ostringstream o;
    o << "the front reached the end of the bed (x = " << front << " m of " << x_end_
      << " m); rerun with a longer bed, e.g. --set bed.length=" << 2 * bed_length_;
    throw RunError(o.str());
  }
  if (pending_) return false;
  if (s.time < gate_removal_) return false;  // a lifted gate still stands: never at rest before it is gone
  const bool slow = kinetic(s) < ke_fraction_ * pe0_ && s.time - stages_.back().start_time >= min_time_;
  if (!slow) {
    rest_since_ = -1;
    return false;
  }
  if (rest_since_ < 0) rest_since_ = s.time;
  if (s.time - rest_since_ >= rest_duration_) {
    Stage& st = stages_.back();
    st.rest_time = rest_since_;
    st.runout = geometry::front_position(s, 0, strays_) - x_gate_;
    Profile pr = profile(s);
    st.final_height = pr.hmax;
    st.profile_csv = std::move(pr.csv);
    time_to_rest_ = rest_since_;
    if (stages_.size() < schedule_.size()) {  // the next part goes on at the next step
      pending_ = true;
      rest_since_ = -1;
      return false;
    }
    std::ostringstream o;
    o << "at rest (kinetic energy < " << ke_fraction_ << " of the potential energy since t = " << rest_since_ << " s";
    if (schedule_.size() > 1) o << ", stage " << stages_.size() << " of " << schedule_.size();
    o << ")";
    why = o.str();
    return true;
  }
  return false;
}

ColumnCollapse::Profile ColumnCollapse::profile(const State& s) const {
  // deposit surface (geometry::surface_heights): the highest material particle + dx/2 in bins of width dx along the
  // bed of the particles that chains of neighbours within 2h connect to the bed (geometry::connected_to_base).
  // Detached grains are not deposit: those not so connected (falling, thrown up), and particles beyond the front (geometry::front_position, the runout's own
  // rule: groups of at most strays_ particles more than 2h ahead of the rest) are left out, on both sides of a
  // full-width run. One particle centre fills a bin: a rule of two particles a bin read a bin of a thin disordered
  // layer that holds one particle centre as a hole of the layer's whole height (docs/validation.md, Table 2)
  const long nb = std::max<long>(1, std::lround((x_end_ - (full_width_ ? -x_end_ : 0.0)) / s.dx));
  const Real xl = full_width_ ? -x_end_ : 0.0;
  const Real x_hi = geometry::front_position(s, 0, strays_);  // the foremost deposit particle + dx/2
  const Real x_lo = full_width_ ? rear_position(s, strays_) : -std::numeric_limits<Real>::infinity();
  const std::vector<std::uint8_t> deposit = geometry::connected_to_base(s, 0.0, 2.0 * s.h);
  const std::vector<Real> top = geometry::surface_heights(s, xl, nb, x_lo, x_hi, &deposit);
  Profile pr;
  std::ostringstream csv;
  csv << "x,height\n";
  for (long b = 0; b < nb; ++b) {
    const Real h = top[static_cast<std::size_t>(b)];
    pr.hmax = std::max(pr.hmax, h);
    pr.x.push_back(xl + (b + 0.5) * s.dx);
    pr.h.push_back(h);
    csv << pr.x.back() << ',' << h << '\n';
  }
  pr.csv = csv.str();
  return pr;
}

namespace {
/// Slope angle [deg] of the least-squares line h(x) through the bins with lo <= h <= hi and x on the chosen side
/// (sign = +1: x >= 0, descending flank; -1: x <= 0); NaN with fewer than 3 bins.
Real flank_angle(const std::vector<Real>& x, const std::vector<Real>& h, Real lo, Real hi, int sign) {
  Real n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t b = 0; b < x.size(); ++b) {
    if (h[b] < lo || h[b] > hi || sign * x[b] < 0) continue;
    const Real u = sign * x[b];
    n += 1, sx += u, sy += h[b], sxx += u * u, sxy += u * h[b];
  }
  const Real den = n * sxx - sx * sx;
  if (n < 3 || !(den > 0)) return std::numeric_limits<Real>::quiet_NaN();
  const Real slope = (n * sxy - sx * sy) / den;
  return std::atan(-slope) * 180.0 / std::numbers::pi;
}
}  // namespace

void ColumnCollapse::results(const State& s, Columns& r, const std::filesystem::path& dir) {
  const Real front = geometry::front_position(s, 0, strays_);
  const Real a = a_total_;
  const Profile pr = profile(s);
  write_file_atomic(dir / "deposit_profile.csv", pr.csv);
  const Real hmax = pr.hmax;
  // slope of the flank(s) between 10% and 90% of the largest height: no plateau, no toe
  const Real lo = 0.1 * hmax, hi = 0.9 * hmax;
  const Real right = flank_angle(pr.x, pr.h, lo, hi, +1);
  Real slope = right;
  if (full_width_) {
    const Real left = flank_angle(pr.x, pr.h, lo, hi, -1);
    slope = 0.5 * (left + right);
    r.emplace_back("slope_angle_left", left);
    r.emplace_back("slope_angle_right", right);
  } else if (symmetric_) {
    r.emplace_back("slope_angle_right", right);  // the half domain has the one flank x >= 0
  }
  std::ostringstream st;
  st << "stage,aspect_ratio,start_time,rest_time,runout,runout_normalised,final_height,particles\n"
     << std::setprecision(10);
  for (std::size_t k = 0; k < stages_.size(); ++k) {
    const Stage& g = stages_[k];
    st << k + 1 << ',' << g.aspect_ratio << ',' << g.start_time << ',' << g.rest_time << ',' << g.runout << ','
       << g.runout / d_i_ << ',' << g.final_height << ',' << g.particles << '\n';
    if (!g.profile_csv.empty())
      write_file_atomic(dir / ("deposit_profile_stage_" + std::to_string(k + 1) + ".csv"), g.profile_csv);
  }
  write_file_atomic(dir / "release_stages.csv", st.str());
  const Real runout = front - x_gate_;
  r.emplace_back("aspect_ratio", a);
  r.emplace_back("runout", runout);
  r.emplace_back("runout_normalised", runout / d_i_);
  r.emplace_back("final_height", hmax);
  r.emplace_back("final_height_normalised", hmax / d_i_);
  r.emplace_back("time_to_rest", time_to_rest_);
  r.emplace_back("lube_runout_normalised", lube_runout(a));
  r.emplace_back("runout_deviation_from_lube", (runout / d_i_) / lube_runout(a) - 1.0);
  const auto [band_lo, band_hi] = lube_band(a);  // horizontal bed: the law's +-15%, the transition's band
  r.emplace_back("lube_band_low_normalised", band_lo);
  r.emplace_back("lube_band_high_normalised", band_hi);
  r.emplace_back("material_particles", static_cast<double>(s.particles.count(Kind::material)));
  // 1: a symmetric release run as the half x >= 0 (particle counts and mass are one side's); 0 otherwise
  r.emplace_back("half_domain", symmetric_ && !full_width_ ? 1.0 : 0.0);
  // the smallest x any material particle reached, checked every step: >= 0 behind a back wall or symmetry plane
  r.emplace_back("min_material_x", std::min(min_x_, rear_position(s, 0)));
  if (full_width_) {
    // the left side's runout, measured like the right one (strays discarded, dx/2 added): their difference is the
    // asymmetry of the full-width run
    r.emplace_back("runout_left", -rear_position(s, strays_) - x_gate_);
  }
  r.emplace_back("stages", static_cast<double>(stages_.size()));
  r.emplace_back("stages_planned", static_cast<double>(schedule_.size()));
  r.emplace_back("min_spacing_at_placement",
                 std::isfinite(min_spacing_) ? min_spacing_ : std::numeric_limits<Real>::quiet_NaN());
  r.emplace_back("slope_angle", slope);
  r.emplace_back("slow_release_runout_normalised", slow_release_runout(a, slope * std::numbers::pi / 180.0));
}

void ColumnCollapse::save(CheckpointWriter& w) const {
  w.put("column_collapse.stages", static_cast<std::uint64_t>(stages_.size()));
  for (const Stage& st : stages_) {
    w.put("aspect_ratio", st.aspect_ratio), w.put("start_time", st.start_time), w.put("rest_time", st.rest_time);
    w.put("runout", st.runout), w.put("final_height", st.final_height), w.put("particles", st.particles);
    w.put("profile_csv", st.profile_csv);
  }
  w.put("column_collapse.pending", pending_), w.put("column_collapse.min_spacing", min_spacing_);
  w.put("column_collapse.pe0", pe0_), w.put("column_collapse.rest_since", rest_since_);
  w.put("column_collapse.time_to_rest", time_to_rest_), w.put("column_collapse.min_x", min_x_);
  w.put("column_collapse.gate_removal", gate_removal_);
}

void ColumnCollapse::load(CheckpointReader& r) {
  stages_.resize(r.get<std::uint64_t>("column_collapse.stages"));
  for (Stage& st : stages_) {
    r.get("aspect_ratio", st.aspect_ratio), r.get("start_time", st.start_time), r.get("rest_time", st.rest_time);
    r.get("runout", st.runout), r.get("final_height", st.final_height), r.get("particles", st.particles);
    r.get("profile_csv", st.profile_csv);
  }
  r.get("column_collapse.pending", pending_), r.get("column_collapse.min_spacing", min_spacing_);
  r.get("column_collapse.pe0", pe0_), r.get("column_collapse.rest_since", rest_since_);
  r.get("column_collapse.time_to_rest", time_to_rest_), r.get("column_collapse.min_x", min_x_);
  r.get("column_collapse.gate_removal", gate_removal_);
}

}  // namespace talus::scenes
