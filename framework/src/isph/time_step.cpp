#include "talus/isph/time_step.hpp"

#include "talus/halo.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "../format.hpp"
#include "talus/scene.hpp"

namespace talus::isph {

using detail::fmt;

TimeStep::Options TimeStep::Options::parse(const Params& time, const Params& stress) {
  Options o;
  o.cfl = time.real("cfl");
  o.viscous_number = time.real("viscous_number");
  o.force_number = time.real("force_number");
  o.dt_max = time.real("dt_max");
  o.dt_min = time.real("dt_min");
  o.dt_initial = time.real("dt_initial");
  o.dt_growth = time.real("dt_growth");
  o.viscous_limit = stress.string("integration") != "implicit";
  return o;
}

Real TimeStep::select(const State& s, const Rheology& rheology, Real end_time) {
  const auto& ps = s.particles;
  Real vmax = 0.0, etamax = 0.0;
  for (std::size_t i = 0; i < ps.owned(); ++i) {
    if (!is_material(ps.kind[i])) continue;
    vmax = std::max(vmax, ps.v[i].norm());
    etamax = std::max(etamax, ps.eta[i]);
  }
  if (halo::distributed(s)) {
    double m[2] = {vmax, etamax};
    s.distribution->max(m);
    vmax = m[0], etamax = m[1];
  }
  const Real inf = std::numeric_limits<Real>::infinity();
  dt_cfl = vmax > 0 ? opt_.cfl * s.h / vmax : inf;
  dt_viscous = etamax > 0 && opt_.viscous_limit ? opt_.viscous_number * s.rho0 * s.h * s.h / etamax : inf;
  const Real g = s.gravity.norm();
  const Real a = std::max(g, acceleration);
  dt_force = a > 0 ? opt_.force_number * std::sqrt(s.h / a) : inf;
  Real dt = opt_.dt_max;
  limit = "dt_max";
  if (last_dt == 0) {
    if (opt_.dt_initial < dt) dt = opt_.dt_initial, limit = "initial";
  } else if (last_dt > 0 && opt_.dt_growth * last_dt < dt) {
    dt = opt_.dt_growth * last_dt, limit = "growth";
  }
  if (dt_cfl < dt) dt = dt_cfl, limit = "cfl";
  if (dt_viscous < dt) dt = dt_viscous, limit = "viscous";
  if (dt_force < dt) dt = dt_force, limit = "force";
  dt_rheology = halo::min(s, rheology.max_time_step(s));  // the law's own limit (infinity for most)
  if (dt_rheology < dt) dt = dt_rheology, limit = "rheology";
  if (s.time + dt > end_time && end_time > s.time) {
    dt = end_time - s.time;
    if (dt < 1e-12) dt = 1e-12;
    limit = "end_time";
  }
  if (dt < opt_.dt_min)
    throw RunError("time step " + fmt(dt) + " s fell below time.dt_min = " + fmt(opt_.dt_min) + " s (limits: cfl " +
                   fmt(dt_cfl) + " s, viscous " + fmt(dt_viscous) + " s, force " + fmt(dt_force) + " s, rheology " +
                   fmt(dt_rheology) + " s; max speed " + fmt(vmax) + " m/s, max effective viscosity " + fmt(etamax) +
                   " Pa s)" +
                   (limit == "viscous" ? "; the explicit viscous limit binds: use stress.integration=implicit" : ""));
  ++counts[limit];
  last_dt = dt;
  v_start_.assign(ps.v.begin(), ps.v.end());
  return dt;
}

void TimeStep::observe(const State& s) {
  const auto& ps = s.particles;
  acceleration = 0;
  if (!(last_dt > 0)) return;
  Real dv = 0;
  for (std::size_t i = 0; i < ps.owned() && v_start_.size() == ps.size(); ++i)
    if (is_material(ps.kind[i])) dv = std::max(dv, (ps.v[i] - v_start_[i]).norm());
  acceleration = halo::max(s, dv) / last_dt;
}

}  // namespace talus::isph
