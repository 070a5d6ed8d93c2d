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
                                           std::vector<Real>& rhs, std::vector<Real>& x,
                                           const std::function<void(SparseSystem&)>& stamp_values) {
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
  stamp_values(M);
  ImplicitStressStats st;
  // both components at once (one preconditioner set-up; a solver may run them concurrently)
  rhs.resize(kDim * n);
  x.resize(kDim * n);
  std::span<const Real> bs[kDim];
  std::span<Real> xs[kDim];
  for (int c = 0; c < kDim; ++c) {
    Real* rc = rhs.data() + c * n;
    Real* xc = x.data() + c * n;
    bs[c] = std::span<const Real>(rc, n);
    xs[c] = std::span<Real>(xc, n);
  }
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t ai = 0; ai < nn; ++ai) {
    const std::size_t a = static_cast<std::size_t>(ai);
    if (!is_material(ps.kind[a])) {
      for (int c = 0; c < kDim; ++c) rhs[c * n + a] = x[c * n + a] = ps.v[a][c];
      continue;
    }
    Vec r = rhs_velocity[a];
    // known neighbour velocities (no-slip walls) move to the right-hand side: -dt k_ab (v_a - v_b) -> -dt k_ab v_b
    for (std::size_t q = P.offset[a]; q < P.offset[a + 1]; ++q) {
      const Index j = P.j[q];
      if (use[j] && !is_material(ps.kind[j])) r -= dt * morris_k(s, a, q, eps2) * known_velocity[j];
    }
    for (int c = 0; c < kDim; ++c) {
      rhs[c * n + a] = r[c];
      x[c * n + a] = ps.v[a][c];  // warm start from v^n
    }
  }
  const std::vector<SolveStats> ss = solver.solve_multiple(M, bs, xs);
  for (const SolveStats& one : ss) {
    st.iterations += one.iterations;
    st.residual = std::max(st.residual, one.residual);
    st.converged = st.converged && one.converged;
  }
  for (std::size_t a = 0; a < n; ++a)
    for (int c = 0; c < kDim; ++c) vstar[a][c] = is_material(ps.kind[a]) ? x[c * n + a] : ps.v[a][c];
  st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return st;
}

}  // namespace talus::detail
