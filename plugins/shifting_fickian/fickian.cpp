#include "fickian.hpp"

#include <Eigen/LU>

#include <algorithm>
#include <limits>

#include "talus/stage_times.hpp"

namespace talus::shifting {

void FickianOptions::declare(ParamDecl& d) {
  d.real("tensile_r", 0.2, "-", Range::closed(0.0, 1.0),
         "R of the anti-clustering term: grad C_a = sum_b V_b (1 + R (W_ab / W(dx))^n) grad_a W_ab (Lind et al. "
         "2012: 0.2)")
      .integer("tensile_n", 4, Range::closed(1, 8), "n of the anti-clustering term (Lind et al. 2012: 4)")
      .real("max_shift", 0.1, "dx", Range::open_closed(0.0, 1.0), "largest shift per step, in particle spacings")
      .choice("surface", "tangential", {"tangential", "none", "full"},
              "free-surface particles and material particles within the kernel support of one: tangential = "
              "shifted along the surface only (Lind et al. 2012), none = not shifted, full = like interior ones")
      .choice("walls", "full", {"full", "tangential"},
              "material particles next to a wall: full = shifted like the others; tangential = for a particle nearer "
              "to a boundary particle than the spacing dx (nearer the wall line than the lattice's first row), the "
              "part of the shift into the wall (along the kernel-weighted direction to its boundary neighbours) is "
              "removed, so that shifting does not carry it across (with boundary.penetration: contact)")
      .boolean("taylor_correction", true,
               "carry velocity and pressure to the shifted position: f += dr . grad f (corrected gradient)")
      .choice("taylor_velocity", "bounded", {"bounded", "linear"},
              "the velocity's Taylor correction dv_a = dr_a . grad v_a: bounded = each component kept within the "
              "range of the particle's and its velocity neighbours' values (Barth & Jespersen 1989), so that a shift "
              "out of the support (the tip of a jet) does not extrapolate a particle faster than all its neighbours "
              "to a still larger speed; linear = as computed");
}

FickianOptions FickianOptions::parse(const Params& p) {
  FickianOptions o;
  o.tensile_r = p.real("tensile_r");
  o.tensile_n = static_cast<int>(p.integer("tensile_n"));
  o.max_shift = p.real("max_shift");
  const std::string& surf = p.string("surface");
  o.surface = surf == "none" ? Surface::none : surf == "tangential" ? Surface::tangential : Surface::full;
  o.taylor = p.boolean("taylor_correction");
  o.walls_tangential = p.string("walls") == "tangential";
  o.taylor_bounded = p.string("taylor_velocity") == "bounded";
  return o;
}

void Lind2012Shifting::declare(ParamDecl& d) {
  d.real("diffusion", 0.5, "-", Range::closed(0.0, 5.0), "D / h^2 (Lind et al. 2012: 0.5)");
  FickianOptions::declare(d);
}
void Skillen2013Shifting::declare(ParamDecl& d) {
  d.real("shift_number", 2.0, "-", Range::closed(0.0, 20.0),
         "A in D = A h |v| dt (Skillen et al. 2013: 1 to 6, typically 2)");
  FickianOptions::declare(d);
}

template <class Model>
void Fickian<Model>::setup(const State& s, const Kernel& kernel) {
  Real r = s.dx, w = 0, dw = 0;
  kernel.evaluate(std::span<const Real>(&r, 1), s.h, std::span<Real>(&w, 1), std::span<Real>(&dw, 1));
  w_dx_ = w > 0 ? w : 1.0;
}

template <class Model>
void Fickian<Model>::shift(State& s, const ShiftInput& in) {
  auto& ps = s.particles;
  const auto& P = s.pairs;
  const std::size_t n = ps.size();
  const std::ptrdiff_t nn = static_cast<std::ptrdiff_t>(n);
  const Real dt = in.dt;
  near_surface_.assign(n, 0);
  dr_.resize(n);
  const Real support2 = in.support * in.support;
  for (std::size_t a = 0; a < n; ++a) {
    if (!is_material(ps.kind[a]) || !ps.free_surface[a]) continue;
    near_surface_[a] = 1;
    for (std::size_t q = P.offset[a]; q < P.offset[a + 1]; ++q)
      if (P.r[q] * P.r[q] < support2) near_surface_[P.j[q]] = 1;
  }
  const Real max_dr = opt_.max_shift * s.dx;
  const bool surface_none = opt_.surface == FickianOptions::Surface::none;
  const bool tangential = opt_.surface == FickianOptions::Surface::tangential;
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t a = 0; a < nn; ++a) {
    dr_[a].setZero();
    if (!is_material(ps.kind[a])) continue;
    if (near_surface_[a] && surface_none) continue;
    Vec gc = Vec::Zero(), nrm = Vec::Zero();
    for (std::size_t q = P.offset[a]; q < P.offset[a + 1]; ++q) {
      const Index b = P.j[q];
      const Real Vb = ps.m[b] / ps.rho[b];
      const Real w = P.W[q] / w_dx_;
      Real wn = w;
      for (int k = 1; k < opt_.tensile_n; ++k) wn *= w;  // (W_ab / W(dx))^n, n small
      gc.noalias() += Vb * (1.0 + opt_.tensile_r * wn) * P.gradW[q];
      nrm.noalias() += Vb * P.gradW_c[q];
    }
    const Real D = model_.coefficient(s.h, ps.v[a].norm(), dt);
    Vec dr = -D * gc;
    if (near_surface_[a] && tangential) {
      const Real nn2 = nrm.squaredNorm();
      if (nn2 > 0) dr -= (dr.dot(nrm) / nn2) * nrm;
    }
    if (opt_.walls_tangential) {  // no shift into a wall: remove the part along the direction to the boundary
      Vec toward = Vec::Zero();
      Real nearest = std::numeric_limits<Real>::infinity();
      for (std::size_t q = P.offset[a]; q < P.offset[a + 1]; ++q)
        if (!is_material(ps.kind[P.j[q]])) toward.noalias() -= P.W[q] * P.xab[q], nearest = std::min(nearest, P.r[q]);
      const Real t2 = toward.squaredNorm();
      // only closer to the wall's first dummy row than the lattice's spacing (nearer the line than the first row)
      if (nearest < s.dx && t2 > 0.0 && dr.dot(toward) > 0.0) dr -= (dr.dot(toward) / t2) * toward;
    }
    const Real len = dr.norm();
    if (len > max_dr) dr *= max_dr / len;
    dr_[a] = dr;
  }
  const bool per_pair = !in.wall_dp.empty();
  if (opt_.taylor) {
    v_.resize(n);
    p_.resize(n);
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t a = 0; a < nn; ++a) {
      v_[a] = ps.v[a];
      p_[a] = ps.p[a];
      if (!is_material(ps.kind[a]) || dr_[a].isZero()) continue;
      // velocity gradient over the shear participants, renormalised over the same set; pressure over all
      Mat G = Mat::Zero(), Bv = Mat::Zero();
      Vec gp = Vec::Zero();
      Vec lo = ps.v[a], hi = ps.v[a];  // range of the velocity over a and its velocity neighbours
      for (std::size_t q = P.offset[a]; q < P.offset[a + 1]; ++q) {
        const Index b = P.j[q];
        const Real Vb = ps.m[b] / ps.rho[b];
        const Real dp = per_pair && !is_material(ps.kind[b]) ? in.wall_dp[q] : ps.p[b] - ps.p[a];
        gp.noalias() += Vb * dp * P.gradW_c[q];
        if (!in.shear_use[b]) continue;
        G.noalias() += Vb * (ps.v[b] - ps.v[a]) * P.gradW[q].transpose();
        Bv.noalias() -= Vb * P.xab[q] * P.gradW[q].transpose();
        lo = lo.cwiseMin(ps.v[b]), hi = hi.cwiseMax(ps.v[b]);
      }
      const Real det = Bv.determinant();
      if (std::abs(det) > 1e-3 * 0.5 * Bv.squaredNorm()) {
        Vec dv = G * Bv.inverse() * dr_[a];
        // bounded: each component limited to the range lo..hi (Barth & Jespersen 1989). dv = sum_b w_b (v_b - v_a)
        // gives v_a the coefficient 1 + g_a, g_a = -sum_b w_b; where the shift leaves the support (the tip of a
        // jet) g_a > 0 and a particle faster than all its neighbours would be made faster still, step after step
        if (opt_.taylor_bounded) dv = dv.cwiseMin(hi - ps.v[a]).cwiseMax(lo - ps.v[a]);
        v_[a] += dv;
      }
      if (!ps.free_surface[a]) p_[a] += gp.dot(dr_[a]);
    }
  }
  for (std::size_t a = 0; a < n; ++a) {
    if (!is_material(ps.kind[a])) continue;
    ps.x[a] += dr_[a];
    s.domain.wrap(ps.x[a]);
    if (opt_.taylor) ps.v[a] = v_[a], ps.p[a] = p_[a];
  }
}

template class Fickian<Lind2012>;
template class Fickian<Skillen2013>;

}  // namespace talus::shifting
