#include "implicit_stress.hpp"

#include <algorithm>
#include <chrono>

namespace talus::detail {

namespace {
inline Real morris_k(const State& s, std::size_t a, std::size_t q, Real eps2) {
  const auto& ps = s.particles;
  const auto& P = s.pairs;
  const Index b = P.j[q];
  const Real mab = 0.5 * (ps.m[a] + ps.m[b]);
  const Real eab = 0.5 * (ps.eta[a] + ps.eta[b]);
  return 2.0 * mab * eab / (ps.rho[a] * ps.rho[b]) * P.xab[q].dot(P.gradW[q]) / (P.r[q] * P.r[q] + eps2);
}
}  // namespace

void morris_viscous(const State& s, std::span<const std::uint8_t> use, Real eps2, std::span<const Vec> v,
                    std::span<Vec> out) {
  const auto& ps = s.particles;
  const auto& P = s.pairs;
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(ps.size());
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t a = 0; a < n; ++a) {
    Vec f = Vec::Zero();
    if (is_material(ps.kind[a]))
      for (std::size_t q = P.offset[a]; q < P.offset[a + 1]; ++q) {
        const Index b = P.j[q];
        if (!use[b]) continue;
        f.noalias() += morris_k(s, a, q, eps2) * (v[a] - v[b]);
      }
    out[a] = f;
  }
}

ImplicitStressStats implicit_viscous_solve(const State& s, std::span<const std::uint8_t> use, Real eps2, Real dt,
                                           std::span<const std::size_t> pair_slot,
                                           std::span<const std::size_t> diag_slot, SparseSystem& M,
                                           PressureSolver& solver, std::span<const Vec> rhs_velocity,
                                           std::span<const Vec> known_velocity, std::span<Vec> vstar,
                                           std::vector<Real>& rhs, std::vector<Real>& x) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto& ps = s.particles;
  const auto& P = s.pairs;
  const std::size_t n = ps.size();
  // Matrix: material rows are unknowns; every other row is the identity with its known velocity.
  const std::ptrdiff_t nn = static_cast<std::ptrdiff_t>(n);
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t a = 0; a < nn; ++a) {
    const bool unknown = is_material(ps.kind[a]);
    Real diag = 1.0;
    for (std::size_t q = P.offset[a]; q < P.offset[a + 1]; ++q) {
      const Index b = P.j[q];
      Real v = 0.0;
      if (unknown && use[b]) {
        const Real k = dt * morris_k(s, static_cast<std::size_t>(a), q, eps2);  // <= 0
        diag -= k;
        if (is_material(ps.kind[b])) v = k;
      }
      M.val[pair_slot[q]] = v;
    }
    M.val[diag_slot[a]] = diag;
  }
  ImplicitStressStats st;
  rhs.resize(n);
  x.resize(n);
  for (int c = 0; c < kDim; ++c) {
    for (std::size_t a = 0; a < n; ++a) {
      if (!is_material(ps.kind[a])) {
        rhs[a] = ps.v[a][c];
        x[a] = ps.v[a][c];
        continue;
      }
      Real r = rhs_velocity[a][c];
      // known neighbour velocities (no-slip walls) move to the right-hand side: -dt k_ab (v_a - v_b) -> -dt k_ab v_b
      for (std::size_t q = P.offset[a]; q < P.offset[a + 1]; ++q) {
        const Index j = P.j[q];
        if (use[j] && !is_material(ps.kind[j])) r -= dt * morris_k(s, a, q, eps2) * known_velocity[j][c];
      }
      rhs[a] = r;
      x[a] = ps.v[a][c];  // warm start from v^n
    }
    SolveStats ss = solver.solve(M, rhs, x);
    st.iterations += ss.iterations;
    st.residual = std::max(st.residual, ss.residual);
    st.converged = st.converged && ss.converged;
    for (std::size_t a = 0; a < n; ++a) vstar[a][c] = is_material(ps.kind[a]) ? x[a] : ps.v[a][c];
  }
  st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return st;
}

}  // namespace talus::detail
