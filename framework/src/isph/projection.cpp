#include "talus/isph/projection.hpp"

#include <algorithm>
#include <cmath>

#include "../complementarity.hpp"
#include "../format.hpp"
#include "talus/halo.hpp"
#include "talus/scene.hpp"

namespace talus::isph {

using detail::fmt;

namespace {
// Walls evaluated per pair: rows whose support is mostly wall take the wall pressure from the previous p_a (a
// Dirichlet value), blended with the exact flux form between these material shares of the diagonal.
constexpr Real kWallShareLagged = 0.5, kWallShareImplicit = 0.7;
// Largest gain of the first-order Laplacian correction's lagged feedback of p_a onto itself.
constexpr Real kFirstOrderGain = 0.25;
}  // namespace

Projection::Options Projection::Options::parse(const Params& projection, const Params& sph, const Params& stress) {
  Options o;
  o.source = projection.string("source") == "mixed" ? Source::mixed : Source::divergence;
  o.density_relaxation = projection.real("density_relaxation");
  o.density_signed = projection.string("density_error") == "signed";
  o.laplacian_first_order = sph.string("laplacian") == "first_order";
  o.laplacian_regularisation = sph.real("laplacian_regularisation");
  o.no_tension = projection.boolean("no_tension");
  o.complementarity = o.no_tension && projection.string("no_tension_method") == "complementarity";
  o.complementarity_max = static_cast<int>(projection.integer("complementarity_iterations"));
  o.max_residual = projection.real("max_residual");
  o.surface_overburden = stress.string("surface_pressure") == "overburden";
  return o;
}

/// Eqs. 17-19 at the intermediate positions: A p = -div(v*)/dt, p = 0 on free-surface particles. source = mixed adds
/// the relaxed density-invariance term of Asai et al. (2012, J. Appl. Math. 2012:139583), + alpha (rho*_a - rho_ref)
/// / (rho_ref dt^2) on material rows, rho* the summation density at x*. Boundary particles are unknowns with the same
/// source when the walls are in the PPE, their divergence computed with the wall velocity: the velocity jump between
/// material and wall is seen from both sides of the wall line (leaving out the wall side halves the pressure that
/// stops the material: 53% of hydrostatic). Walls evaluated per pair (Boundary::pressure_per_pair) enter as the
/// material's own extension p_w|a = p_a + dp_aw: an exact Neumann flux.
void Projection::assemble(State& s, StepData& d, Real dt, StageTimes& times) {
  auto t = times.time("assembly");
  auto& ps = s.particles;
  const auto& P = s.pairs;
  SparseSystem& A = d.A;
  const std::size_t n = ps.size();
  const bool walls_in_ppe = boundary_.pressure_in_ppe();
  if (!walls_in_ppe) boundary_.set_pressure(s);
  const Real eta2 = opt_.laplacian_regularisation * s.h * s.h;
  d.rhs.assign(n, 0.0);
  d.divergence.assign(n, 0.0);
  // unknown: material not on the free surface, and boundary particles when walls are in the PPE
  std::vector<std::uint8_t>& unknown = d.unknown;
  unknown.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    unknown[i] = is_material(ps.kind[i]) ? !ps.free_surface[i] : walls_in_ppe;
    // the Dirichlet value of the free surface must be in place before the rows of its neighbours are assembled
    if (is_material(ps.kind[i]) && ps.free_surface[i]) ps.p[i] = opt_.surface_overburden ? surface_value(s, i) : 0.0;
  }
  // distributed: the ghosts' known pressures (walls set by the boundary, the free surface's values) as their owners
  // computed them, from complete neighbourhoods
  halo::refresh(s, ps.p);
  const bool first_order = opt_.laplacian_first_order;
  const std::ptrdiff_t nn = static_cast<std::ptrdiff_t>(n);
  d.per_pair_walls = boundary_.pressure_per_pair();
  if (d.per_pair_walls) {
    d.wall_dp.resize(P.pairs());
    boundary_.pair_pressure(s, dt, d.wall_dp);
  }
  const bool per_pair = d.per_pair_walls;
  const bool incremental = d.incremental;  // never with per-pair walls: refused at set-up
  const bool source_divergence = true;
  const bool source_density = opt_.source == Source::mixed;
  const std::vector<Real>& wall_dp = d.wall_dp;
  const std::vector<Vec>& gp = d.grad_p;
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t a = 0; a < nn; ++a) {
    Real diag = 0.0, known = 0.0, div = 0.0, wall_source = 0.0, wall_c = 0.0, wall_cdp = 0.0;
    Real lap_old = 0.0;  // incremental: (L p^k)_a = -sum_b c_ab (p_b - p_a), the matrix's own operator on p^k
    Vec k = Vec::Zero(), grad_p = Vec::Zero();  // first moment sum_b c_ab x_ab and lagged grad p (first_order)
    Vec s_a = Vec::Zero();                      // sum_b V_b gradW_c_ab: how grad p_a depends on p_a itself
    for (std::size_t q = P.offset[a]; q < P.offset[a + 1]; ++q) {
      const Index b = P.j[q];
      const Real c = laplacian_coefficient(s, static_cast<std::size_t>(a), q, eta2);
      const bool wall_pair = per_pair && is_material(ps.kind[a]) && !is_material(ps.kind[b]);
      if (first_order) {
        k.noalias() += c * P.xab[q];
        const Real dp = wall_pair ? wall_dp[q] : ps.p[b] - ps.p[a];
        grad_p.noalias() += (ps.m[b] / ps.rho[b]) * dp * P.gradW_c[q];
        if (!wall_pair) s_a.noalias() += (ps.m[b] / ps.rho[b]) * P.gradW_c[q];
      }
      if (wall_pair) {
        // p_b = p_a + dp_ab, the wall's pressure as a's own extension (blended below)
        A.val[d.pair_slot[q]] = 0.0;
        wall_c += c;
        wall_cdp += c * wall_dp[q];
        continue;
      }
      // c < 0; row a of A = -L: A_aa = -sum c, A_ab = c (b unknown); known p_b moves to the right-hand side.
      diag -= c;
      if (unknown[a] && unknown[b]) A.val[d.pair_slot[q]] = c;
      else {
        A.val[d.pair_slot[q]] = 0.0;
        if (unknown[a]) known += c * ps.p[b];  // p_b is known (0 on the free surface, or set by the boundary)
      }
      // walls with known (extrapolated) pressure carry the no-penetration condition in that pressure; they do not
      // enter the divergence (v_b = v_a), or the wall would be counted twice
      if (incremental) lap_old -= c * (ps.p[b] - ps.p[a]);
      if (walls_in_ppe || is_material(ps.kind[b])) {
        if (incremental) {  // div(v'), v' = v* - dt grad p^k / rho (gp is 0 on wall particles)
          const Vec vb = is_material(ps.kind[b]) ? Vec(ps.v[b] - dt * gp[b]) : ps.v[b];
          div += (ps.m[b] / ps.rho[b]) * (vb - (ps.v[a] - dt * gp[a])).dot(P.gradW_c[q]);
        } else {
          div += (ps.m[b] / ps.rho[b]) * (ps.v[b] - ps.v[a]).dot(P.gradW_c[q]);
        }
      }
    }
    if (wall_c != 0.0) {
      // Implicit (flux) form: c (p_a - p_w|a) = -c dp_aw, the exact Neumann condition; it leaves a row whose support
      // is mostly wall (the tip of a film on the bed: material share of the diagonal 0.34, against 0.67 along a
      // straight wall and 0.42 in a corner) nearly undetermined, and a splash then diverges. Such rows take the
      // wall pressure from the previous p_a instead (a Dirichlet value, p_w|a = p_a^old + dp_aw), blended with
      // theta = material share between kWallShareLagged and kWallShareImplicit.
      const Real share = diag / (diag - wall_c);
      const Real theta =
          std::clamp((share - kWallShareLagged) / (kWallShareImplicit - kWallShareLagged), Real(0), Real(1));
      wall_source = theta * wall_cdp;
      diag -= (1.0 - theta) * wall_c;
      if (unknown[a]) known += (1.0 - theta) * (wall_c * ps.p[a] + wall_cdp);
    }
    d.divergence[a] = div;
    if (unknown[a]) {
      A.val[d.diag_slot[a]] = diag;
      // first_order: L p - k_a . grad p_a vanishes for every linear p, also where the support is truncated (free
      // surface); with grad p lagged by one step the matrix stays the symmetric eq.-19 operator. The lagged term
      // feeds p_a back into itself with the gain |k . s_a| / |sum c| (0.003 on the second row of a lattice, 0.47 on
      // a surface row): where it exceeds kFirstOrderGain the correction is scaled down to that gain, so the lag
      // converges (an unflagged particle on a disordered surface otherwise runs away).
      Real correction = 0.0;
      if (first_order) {
        const Real gain = std::abs(k.dot(s_a)) / diag;
        correction = k.dot(grad_p) * (gain > kFirstOrderGain ? kFirstOrderGain / gain : 1.0);
      }
      // A p = -S, S = div(v*)/dt (- alpha eps_a/dt^2 with source = mixed, on material rows only: a wall particle's
      // support is cut by the wall)
      Real source = source_divergence ? div / dt : 0.0;
      // incremental: L p^{k+1} - corr(p^k) = S(v') + L p^k - corr(p^k), i.e. L (p^{k+1} - p^k) = S(v')
      if (incremental) source += lap_old - correction;
      if (source_density && is_material(ps.kind[a]))
        source -= opt_.density_relaxation * density_error(s, d, static_cast<std::size_t>(a)) / (dt * dt);
      d.rhs[a] = -source - known - correction - wall_source;
    } else {
      A.val[d.diag_slot[a]] = 1.0;
      d.rhs[a] = ps.p[a];  // the Dirichlet value set above (free surface) or by the boundary
    }
  }
  // an unknown row with no coupling (isolated particle) would make A singular: pin it to p = 0
  for (std::size_t a = 0; a < n; ++a)
    if (unknown[a] && !(A.val[d.diag_slot[a]] > 0.0)) A.val[d.diag_slot[a]] = 1.0, d.rhs[a] = 0.0;
  stamp_(A, d.values);  // the coupled step's sweeps re-assemble the same matrix: same id
}

/// stress.surface_pressure = overburden: Dirichlet value of free-surface particle i, rho0 max(0, -g.n) dx/2 with
/// n = -sum_b V_b gradW_c_ab / |.| its outward normal (pairs at x*), rho0 |g| dx/2 where the sum vanishes.
Real Projection::surface_value(const State& s, std::size_t i) const {
  const auto& ps = s.particles;
  const auto& P = s.pairs;
  Vec nrm = Vec::Zero();
  for (std::size_t q = P.offset[i]; q < P.offset[i + 1]; ++q)
    nrm.noalias() -= (ps.m[P.j[q]] / ps.rho[P.j[q]]) * P.gradW_c[q];
  const Real len = nrm.norm();
  const Real gn = len > 1e-6 / s.dx ? -s.gravity.dot(nrm) / len : s.gravity.norm();
  return 0.5 * s.rho0 * std::max(Real(0), gn) * s.dx;
}

void Projection::solve(State& s, StepData& d, StageTimes& times) {
  auto t = times.time("pressure_solve");
  auto& ps = s.particles;
  SolveStats st = solver_.solve(d.A, d.rhs, ps.p);
  halo::refresh(s, ps.p);  // distributed: the ghosts' pressures from their owners' rows
  ++d.ppe_solves;
  d.ppe_iterations_total += st.iterations;
  d.ppe_iterations_max = std::max(d.ppe_iterations_max, st.iterations);
  d.last_iterations = st.iterations;
  d.last_residual = st.residual;
  d.worst_residual = std::max(d.worst_residual, st.residual);
  d.solver_setup_s += st.setup_seconds;
  d.solver_solve_s += st.solve_seconds;
  if (!std::isfinite(st.residual))
    throw RunError("pressure solve at step " + std::to_string(s.step) + " (t = " + fmt(s.time) +
                   " s) returned a non-finite residual after " + std::to_string(st.iterations) +
                   " iterations: the pressure equation has non-finite coefficients or source (check the scene's "
                   "density, gravity and sizes)");
  if (!st.converged) {
    ++d.ppe_nonconverged;
    if (!(st.residual <= opt_.max_residual))
      throw RunError("pressure solve did not converge at step " + std::to_string(s.step) + " (t = " + fmt(s.time) +
                     " s): " + std::to_string(st.iterations) + " iterations, relative residual " + fmt(st.residual) +
                     " > projection.max_residual = " + fmt(opt_.max_residual) +
                     (st.message.empty() ? "" : "; " + st.message));
  }
  if (opt_.complementarity) solve_complementarity(s, d);
  if (opt_.no_tension)
    for (std::size_t i = 0; i < ps.size(); ++i)
      if (is_material(ps.kind[i]) && ps.p[i] < 0.0) ps.p[i] = 0.0;
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (!std::isfinite(ps.p[i]))
      throw RunError("pressure is not finite at step " + std::to_string(s.step) + " (particle id " +
                     std::to_string(ps.id[i]) + ")");
}

/// no_tension_method = complementarity: the linear complementarity problem p >= 0, w = A p - b >= 0, p w = 0 on the
/// material unknowns (A an M-matrix: eq. 19 has c_ab < 0 off the diagonal), by the primal-dual active set method
/// (Hintermueller, Ito & Kunisch 2002): the active set F holds the particles at p = 0 whose row is dropped (the
/// material there may dilate); a particle enters F when its solved pressure is negative and leaves it when its own
/// row, evaluated with the current pressures, asks for compression (w_a < 0). The solve is repeated, warm-started,
/// until F is unchanged or complementarity_iterations is reached; the clamp then acts on what the last one left.
void Projection::solve_complementarity(State& s, StepData& d) {
  auto& ps = s.particles;
  const std::size_t n = ps.size();
  candidate_.assign(n, 0);
  for (std::size_t a = 0; a < n; ++a) candidate_[a] = d.unknown[a] && is_material(ps.kind[a]);
  const detail::ComplementarityStats st = detail::solve_complementarity(
      d.A, d.rhs, ps.p, candidate_, opt_.complementarity_max,
      [this](const SparseSystem& sys, std::span<const Real> b, std::span<Real> x) { return solver_.solve(sys, b, x); },
      [&d] { return ++d.values; }, active_);
  d.ppe_solves += st.solves;
  complementarity_solves += st.solves;
  d.ppe_iterations_total += st.iterations;
  d.solver_setup_s += st.setup_seconds;
  d.solver_solve_s += st.solve_seconds;
  if (st.failed) {
    ++d.ppe_nonconverged;
    if (!(st.last.residual <= opt_.max_residual))
      throw RunError("pressure solve (no-tension active set, solve " + std::to_string(st.solves) +
                     ") did not converge at step " + std::to_string(s.step) + " (t = " + fmt(s.time) +
                     " s): relative residual " + fmt(st.last.residual));
  }
  if (!st.finished) ++complementarity_unfinished;
  complementarity_active_max = std::max(complementarity_active_max, st.active);
  last_active = st.active;
}

}  // namespace talus::isph
