#include "talus/isph/stress.hpp"

#include "talus/halo.hpp"

#include "talus/fields.hpp"

namespace talus::isph {

Stress::Options Stress::Options::parse(const Params& stress) {
  Options o;
  o.surface_half_layer = stress.string("surface_pressure") == "half_layer";
  o.keep_velocity_gradient = stress.string("integration") == "implicit" && stress.string("remainder") == "transpose";
  return o;
}

/// Material always, walls if no-slip, except boundary particles the boundary marked free-slip (fields::free_slip,
/// symmetry planes). The velocity boundary particles show is fields::shear_velocity when a module provides it (a
/// no-slip wall mirrored about the wall line, Morris, Fox & Zhu 1997 / Adami, Hu & Adams 2012, so that the
/// material's velocity gradient continues through the wall), else their own (wall) velocity. Positions and the PPE
/// keep the wall velocity.
void Stress::mark_participants(const State& s, StepData& d) const {
  const auto& ps = s.particles;
  d.shear_use.resize(ps.size());
  const bool walls = boundary_.in_shear_sums();
  const std::vector<Real>* free_slip = ps.has_scalar(fields::free_slip) ? &ps.scalar(fields::free_slip) : nullptr;
  for (std::size_t i = 0; i < ps.size(); ++i)
    d.shear_use[i] = is_material(ps.kind[i]) || (walls && !(free_slip && (*free_slip)[i] != 0.0));
  d.shear_v = ps.v;
  if (walls && ps.has_vector(fields::shear_velocity)) {
    const auto& sv = ps.vector(fields::shear_velocity);
    for (std::size_t i = 0; i < ps.size(); ++i)
      if (!is_material(ps.kind[i])) d.shear_v[i] = sv[i];
  }
}

void Stress::strain_rate(State& s, const StepData& d, StageTimes& times) const {
  auto t = times.time("strain_rate");
  auto& ps = s.particles;
  const auto& P = s.pairs;
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(ps.size());
  const bool keep = opt_.keep_velocity_gradient || s.velocity_gradient_wanted;
  if (keep) s.velocity_gradient.resize(ps.size());
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t a = 0; a < n; ++a) {
    Mat g = Mat::Zero();
    if (d.shear_use[a]) {
      for (std::size_t q = P.offset[a]; q < P.offset[a + 1]; ++q) {
        const Index b = P.j[q];
        if (!d.shear_use[b]) continue;
        const Vec dv = (d.shear_v[b] - d.shear_v[a]) * (ps.m[b] / ps.rho[b]);
        g.noalias() += dv * P.gradW_c[q].transpose();
      }
    }
    ps.strain_rate[a] = g + g.transpose();
    if (keep) s.velocity_gradient[a] = g;
  }
  if (keep) halo::refresh(s, s.velocity_gradient);  // distributed: neighbours read it (stress.remainder = transpose)
}

/// state.friction_pressure, which the rheology reads: material_friction_pressure on material particles,
/// fields::shear_pressure on boundary particles of the shear sums when a module provides it (e.g. dummy_particles'
/// friction_pressure: wall_line), else the solved pressure.
void Stress::stress(State& s, const StepData& d, StageTimes& times) {
  auto t = times.time("rheology");
  auto& ps = s.particles;
  const std::vector<Real>* shear_pressure =
      ps.has_scalar(fields::shear_pressure) ? &ps.scalar(fields::shear_pressure) : nullptr;
  s.friction_pressure.resize(ps.size());
  for (std::size_t i = 0; i < ps.size(); ++i)
    s.friction_pressure[i] = is_material(ps.kind[i])            ? material_friction_pressure(s, i)
                             : shear_pressure && d.shear_use[i] ? (*shear_pressure)[i]
                                                                : ps.p[i];
  rheology_.stress(s);
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (!d.shear_use[i]) ps.tau[i].setZero(), ps.eta[i] = 0.0;
}

void Stress::material_friction_pressures(const State& s, std::vector<Real>& out) const {
  const auto& ps = s.particles;
  out.assign(ps.size(), 0.0);
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (is_material(ps.kind[i])) out[i] = material_friction_pressure(s, i);
}

}  // namespace talus::isph
