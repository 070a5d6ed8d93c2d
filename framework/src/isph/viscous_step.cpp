#include "talus/isph/viscous_step.hpp"

#include "talus/halo.hpp"

#include <cmath>

#include "../implicit_stress.hpp"
#include "../format.hpp"
#include "talus/fields.hpp"
#include "talus/scene.hpp"
#include "talus/sph.hpp"

namespace talus::isph {

ViscousStep::Options ViscousStep::Options::parse(const Params& stress, const Params& sph) {
  Options o;
  o.implicit = stress.string("integration") == "implicit";
  const std::string& r = stress.string("remainder");
  o.remainder = r == "transpose" ? Remainder::transpose : r == "none" ? Remainder::none : Remainder::explicit_;
  o.max_residual = stress.real("max_residual");
  o.balanced = stress.string("implicit_forcing") == "pressure_balanced";
  o.material_gradient_at_walls = stress.string("balance_at_walls") == "material_gradient";
  o.picard = static_cast<int>(stress.integer("picard_iterations"));
  o.solver_tolerance = stress.real("solver_tolerance");
  o.laplacian_regularisation = sph.real("laplacian_regularisation");
  return o;
}

/// pressure_balanced (and Picard's end-of-step estimate): the lagged pressure gradient, difference form as the
/// corrector, pairs at x^n.
void ViscousStep::lagged_pressure_gradient(const State& s, const StepData& d) {
  const auto& ps = s.particles;
  const auto& P = s.pairs;
  const std::size_t n = ps.size();
  grad_p_lag_.assign(n, Vec::Zero());
  const bool material_only = opt_.material_gradient_at_walls;
  const bool per_pair = d.per_pair_walls;  // the last assembly's: pairwise wall pressures are not kept
  const auto nn = static_cast<std::ptrdiff_t>(n);
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t ai = 0; ai < nn; ++ai) {
    const auto a = static_cast<std::size_t>(ai);
    if (!is_material(ps.kind[a])) continue;
    if (material_only) {
      bool wall_neighbour = false;
      for (std::size_t q = P.offset[a]; q < P.offset[a + 1] && !wall_neighbour; ++q)
        wall_neighbour = !is_material(ps.kind[P.j[q]]);
      if (wall_neighbour) {
        const Vec gm = sph::material_gradient(s, a, ps.p);
        if (gm.squaredNorm() > 0.0) {
          grad_p_lag_[a] = gm / ps.rho[a];
          continue;
        }
      }
    }
    Vec g = Vec::Zero();
    for (std::size_t q = P.offset[a]; q < P.offset[a + 1]; ++q) {
      const Index b = P.j[q];
      if (per_pair && !is_material(ps.kind[b])) continue;
      g.noalias() += (ps.m[b] / ps.rho[b]) * (ps.p[b] - ps.p[a]) * P.gradW_c[q];
    }
    grad_p_lag_[a] = g / ps.rho[a];
  }
}

void ViscousStep::solve(State& s, StepData& d, Real dt, StageTimes& times) {
  auto t = times.time("implicit_stress");
  auto& ps = s.particles;
  const std::size_t n = ps.size();
  const Real eps2 = opt_.laplacian_regularisation * s.h * s.h;
  const SparseSystem& A = d.A;
  if (M_.pattern_id != A.pattern_id || M_.n != A.n) {
    M_.n = A.n;
    M_.row_ptr = A.row_ptr;
    M_.col = A.col;
    M_.val.assign(A.val.size(), 0.0);
    M_.pattern_id = A.pattern_id;
    M_.ordering_id = A.ordering_id;
    M_.global = A.global;
    M_.owned = A.owned;
    M_.coordinates = A.coordinates;
  }
  rhs_v_.resize(n);
  morris_v_.resize(n);
  const bool remainder = opt_.remainder == Remainder::explicit_;
  if (remainder) detail::morris_viscous(s, d.shear_use, eps2, d.shear_v, morris_v_);
  const bool transpose = opt_.remainder == Remainder::transpose;
  if (transpose) transpose_stress(s, d);
  const bool balanced = opt_.balanced;
  if (balanced || opt_.picard > 0) lagged_pressure_gradient(s, d);
  // the walls' lagged friction (fields::wall_friction): in d.vstar already, added here where the forcing is rebuilt
  const std::vector<Vec>* friction =
      ps.has_vector(fields::wall_friction) ? &ps.vector(fields::wall_friction) : nullptr;
  for (std::size_t a = 0; a < n; ++a) {
    if (!is_material(ps.kind[a])) continue;
    // explicit: v + dt (g + eq14); implicit Morris part removed from it (remainder) or eq. 14 dropped (none)
    rhs_v_[a] = remainder ? Vec(d.vstar[a] + dt * morris_v_[a]) : Vec(ps.v[a] + dt * s.gravity);
    if (friction && !remainder) rhs_v_[a] += dt * (*friction)[a];
    if (transpose) rhs_v_[a] += dt * transpose_f_[a];
    if (balanced) rhs_v_[a] -= dt * grad_p_lag_[a];
  }
  if (keep_forcing_) {  // the forcing without any pressure, for resolve()
    rhs_base_ = rhs_v_;
    if (balanced)
      for (std::size_t a = 0; a < n; ++a)
        if (is_material(ps.kind[a])) rhs_base_[a] += dt * grad_p_lag_[a];
  }
  solve_once(s, d, dt);
  // Picard iterations on eta: the strain rate of the solved velocity, less the pressure impulse the projection will
  // take off (lagged: grad p^n; with pressure_balanced forcing the solve already excludes it), at x^n. d.shear_v is
  // rebuilt by the stress stage at the next step, so its material entries need no restoring.
  for (int k = 0; k < opt_.picard; ++k) {
    for (std::size_t a = 0; a < n; ++a)
      if (is_material(ps.kind[a])) d.shear_v[a] = balanced ? d.vstar[a] : Vec(d.vstar[a] - dt * grad_p_lag_[a]);
    stress_.strain_rate(s, d, times);
    stress_.stress(s, d, times);
    halo::refresh(s);
    solve_once(s, d, dt);
  }
  if (balanced)
    for (std::size_t a = 0; a < n; ++a)
      if (is_material(ps.kind[a])) d.vstar[a] += dt * grad_p_lag_[a];
}

void ViscousStep::resolve(State& s, StepData& d, Real dt, const std::vector<Vec>& gp) {
  const auto& ps = s.particles;
  const std::size_t n = ps.size();
  for (std::size_t a = 0; a < n; ++a)
    if (is_material(ps.kind[a])) rhs_v_[a] = rhs_base_[a] - dt * gp[a];
  solve_once(s, d, dt);
  for (std::size_t a = 0; a < n; ++a)
    if (is_material(ps.kind[a])) d.vstar[a] += dt * gp[a];
}

/// stress.remainder = transpose: div(eta (grad v)^T)_a / rho_a for material particles, with the velocity gradient of
/// the step's strain rate (s.velocity_gradient; the pairs and corrected gradients are still those it used) and the
/// rheology's eta. div(eta gamma_dot) = div(eta grad v) + div(eta (grad v)^T); the implicit Morris operator is the
/// first term, this is the second (for constant eta and div v = 0 it vanishes). T = eta (grad v)^T; div T by the
/// difference form sum_b V_b (T_b - T_a) gradW_c (exact for linear T).
void ViscousStep::transpose_stress(const State& s, const StepData& d) {
  const auto& ps = s.particles;
  const auto& P = s.pairs;
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(ps.size());
  transpose_T_.resize(ps.size());
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t a = 0; a < n; ++a)
    transpose_T_[a] = d.shear_use[a] ? Mat(ps.eta[a] * s.velocity_gradient[a].transpose()) : Mat(Mat::Zero());
  transpose_f_.assign(ps.size(), Vec::Zero());
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t a = 0; a < n; ++a) {
    if (!is_material(ps.kind[a])) continue;
    Vec f = Vec::Zero();
    for (std::size_t q = P.offset[a]; q < P.offset[a + 1]; ++q) {
      const Index b = P.j[q];
      if (!d.shear_use[b]) continue;
      f.noalias() += (ps.m[b] / ps.rho[b]) * ((transpose_T_[b] - transpose_T_[a]) * P.gradW_c[q]);
    }
    transpose_f_[a] = f / ps.rho[a];
  }
}

/// One backward-Euler viscous solve with the current eta: rhs_v_ in, d.vstar out; counted and checked.
void ViscousStep::solve_once(State& s, StepData& d, Real dt) {
  const Real eps2 = opt_.laplacian_regularisation * s.h * s.h;
  detail::ImplicitStressStats st = detail::implicit_viscous_solve(
      s, d.shear_use, eps2, dt, d.pair_slot, d.diag_slot, M_, *solver_, rhs_v_, d.shear_v, d.vstar, work_b_, work_x_,
      [this, &d](SparseSystem& sys) { stamp_(sys, d.values); });  // the same for both components
  halo::refresh(s, d.vstar);  // distributed: the ghosts' rows are not solved here, their owners solved them
  ++solves;
  iterations += st.iterations;
  if (!std::isfinite(st.residual))
    throw RunError("implicit stress solve at step " + std::to_string(s.step) + " (t = " + detail::fmt(s.time) +
                   " s) returned a non-finite residual: the viscous equation has non-finite coefficients");
  if (!st.converged) {
    ++nonconverged;
    if (!(st.residual <= opt_.max_residual))
      throw RunError("implicit stress solve did not converge at step " + std::to_string(s.step) + " (t = " +
                     detail::fmt(s.time) + " s): relative residual " + detail::fmt(st.residual));
  }
}

}  // namespace talus::isph
