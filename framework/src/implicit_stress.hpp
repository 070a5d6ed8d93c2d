#pragma once
// Semi-implicit treatment of the granular (viscoplastic) stress in the predictor.
//
// Static granular regions have a huge effective viscosity eta = mu p / |gamma_dot|, so explicit integration of the
// stress (eq. 14) needs dt <= C rho h^2 / eta_max, orders of magnitude below the CFL step. With eta frozen at its
// value at the start of the step (Picard), the stress divergence is split into
//   div tau = div(eta grad v)  [implicit, Morris et al. 1997 operator]  +  R  [explicit],
//   R = (eq. 14 with v^n) - (the same Morris operator applied to v^n),
// so that the converged operator is still the paper's eq. 14 and only the stiff diffusive part is implicit:
//   v*_a - dt sum_b k_ab (v*_a - v*_b) = v_a + dt (g + R_a),   k_ab = 2 m_ab eta_ab / (rho_a rho_b) x_ab.gradW_ab / (r^2 + e^2)
// with eta_ab = (eta_a + eta_b)/2 and m_ab = (m_a + m_b)/2 (symmetric, so the matrix is SPD and the pressure-solver
// plug-ins solve it, once per velocity component). Boundary particles that take part in the shear sums (no-slip
// walls) enter with their known velocity; free-slip walls do not enter.
#include <functional>
#include <span>
#include <vector>

#include "talus/pressure_solver.hpp"
#include "talus/state.hpp"

namespace talus::detail {

struct ImplicitStressStats {
  int iterations = 0;      // sum over components
  Real residual = 0.0;     // worst component
  bool converged = true;
  double seconds = 0.0;
};

/// Morris viscous operator applied to v (returns (1/rho) div(eta grad v) per particle, zero for non-material).
void morris_viscous(const State& s, std::span<const std::uint8_t> use, Real eps2, std::span<const Vec> v,
                    std::span<Vec> out);

/// Solve the implicit predictor. `rhs_velocity` = v^n + dt (g + R) for material particles (input), `vstar` output.
/// `pattern` provides row_ptr/col (CSR with diagonal, as for the pressure matrix), `pair_slot`/`diag_slot` map pairs
/// and diagonals to value slots. The matrix values are written into `M` (same pattern as the pressure matrix).
/// `known_velocity`: the velocity boundary particles show in the viscous sums (their wall velocity, or a mirrored
/// no-slip velocity when a module provides one; see Simulation's shear velocities); only its boundary entries are read.
/// `stamp_values(M)` is called once the values are written, to set M.values_id (detail::ValuesStamp).
ImplicitStressStats implicit_viscous_solve(const State& s, std::span<const std::uint8_t> use, Real eps2, Real dt,
                                           std::span<const std::size_t> pair_slot,
                                           std::span<const std::size_t> diag_slot, SparseSystem& M,
                                           PressureSolver& solver, std::span<const Vec> rhs_velocity,
                                           std::span<const Vec> known_velocity, std::span<Vec> vstar,
                                           std::vector<Real>& work_b, std::vector<Real>& work_x,
                                           const std::function<void(SparseSystem&)>& stamp_values);

}  // namespace talus::detail
