#include "talus/isph/geometry.hpp"

#include <algorithm>
#include <cmath>

#include "talus/halo.hpp"
#include "talus/sph.hpp"

namespace talus::isph {

Geometry::Options Geometry::Options::parse(const Params& sph) {
  Options o;
  o.skin_fraction = sph.real("neighbour_skin");
  o.sort_interval = static_cast<std::size_t>(sph.integer("sort_interval"));
  o.gradient_correction = sph.boolean("gradient_correction");
  o.correction_floor = sph.real("correction_floor");
  return o;
}

void Geometry::setup(const State& s, StepData& d) const {
  d.support = kernel_.support_radius(s.h);
  d.skin = opt_.skin_fraction * d.support;
  d.rho_ref = lattice_density(s, kernel_, d.support);
}

Real lattice_density(const State& s, const Kernel& kernel, Real support) {
  const int k = static_cast<int>(std::ceil(support / s.dx)) + 1;
  std::vector<Real> r;
  for (int i = -k; i <= k; ++i)
    for (int j = -k; j <= k; ++j)
      if (i != 0 || j != 0) r.push_back(s.dx * std::hypot(Real(i), Real(j)));
  std::vector<Real> w(r.size()), dw(r.size());
  kernel.evaluate(r, s.h, w, dw);
  Real sum = kernel.value_at_zero(s.h);
  for (Real v : w) sum += v;
  const Real rho = s.rho0 * s.dx * s.dx * sum;
  return rho > 0 ? rho : s.rho0;
}

void Geometry::update_neighbours(State& s, StepData& d, StageTimes& times) {
  auto& ps = s.particles;
  if (!d.need_rebuild) {
    Real maxd2 = 0.0;
    for (std::size_t i = 0; i < ps.owned(); ++i)
      maxd2 = std::max(maxd2, s.domain.difference(ps.x[i], x_at_build_[i]).squaredNorm());
    d.need_rebuild = 4.0 * maxd2 > d.skin * d.skin;
  }
  // over processes: every one rebuilds when one must (its particles moved, or were added or removed)
  if (halo::distributed(s)) d.need_rebuild = halo::max(s, d.need_rebuild ? 1.0 : 0.0) > 0.0;
  if (!d.need_rebuild) return;
  auto t = times.time("neighbours");
  const bool distributed = halo::distributed(s);
  halo::redistribute(s, d.support + d.skin, [&] {
    if (d.rebuilds % opt_.sort_interval == 0 || distributed) {  // migration changes the rows anyway
      std::vector<Index> perm = search_.cell_order(ps.x, s.domain, d.support + d.skin);
      ps.permute(perm);
      ++d.ordering;
    }
  });
  x_at_build_ = ps.x;
  build_list(s, d);
  ++d.rebuilds;
  d.need_rebuild = false;
}

/// The Verlet list of the positions x_at_build_, and the pressure-matrix pattern of its pairs.
void Geometry::build_list(State& s, StepData& d) {
  search_.build(x_at_build_, s.domain, d.support + d.skin, s.pairs);
  build_pattern(s, d);
  d.A.pattern_id = search_.graph_id();
  d.A.global = halo::global_rows(s);  // distributed: the rows' global numbering (empty on one process)
  d.A.owned = s.particles.owned();
  d.A.coordinates.clear();
  if (d.A.distributed())
    for (const Vec& x : x_at_build_) d.A.coordinates.insert(d.A.coordinates.end(), x.data(), x.data() + kDim);
}

/// Every Verlet pair plus the diagonal, columns sorted. Rebuilt only with the neighbour list, so between rebuilds the
/// solver sees the same pattern (pattern_id) and only new values.
void Geometry::build_pattern(const State& s, StepData& d) const {
  const std::size_t n = s.particles.size();
  const auto& P = s.pairs;
  SparseSystem& A = d.A;
  if (n != A.n) ++d.ordering;  // particles added (release stage) or removed: rows mean other particles
  A.ordering_id = d.ordering;
  A.n = n;
  A.row_ptr.resize(n + 1);
  A.col.resize(P.pairs() + n);
  A.val.assign(P.pairs() + n, 0.0);
  d.pair_slot.resize(P.pairs());
  d.diag_slot.resize(n);
  // row a holds a's pairs and its diagonal, so it starts at offset[a] + a: the rows fill independently
  const auto nn = static_cast<std::ptrdiff_t>(n);
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t ai = 0; ai < nn; ++ai) {
    const auto a = static_cast<std::size_t>(ai);
    std::size_t k = P.offset[a] + a;
    A.row_ptr[a] = static_cast<int>(k);
    bool diag_done = false;
    for (std::size_t q = P.offset[a]; q < P.offset[a + 1]; ++q) {
      if (!diag_done && P.j[q] > a) {
        d.diag_slot[a] = k;
        A.col[k++] = static_cast<int>(a);
        diag_done = true;
      }
      d.pair_slot[q] = k;
      A.col[k++] = static_cast<int>(P.j[q]);
    }
    if (!diag_done) {
      d.diag_slot[a] = k;
      A.col[k++] = static_cast<int>(a);
    }
  }
  A.row_ptr[n] = static_cast<int>(P.pairs() + n);
}

void Geometry::load(CheckpointReader& r, State& s, StepData& d) {
  r.get("geometry.x_at_build", x_at_build_);
  if (d.need_rebuild || x_at_build_.size() != s.particles.size()) return;  // the next step rebuilds anyway
  build_list(s, d);
}

void Geometry::refresh(State& s, std::span<const std::uint8_t> use, StageTimes& times) const {
  auto t = times.time("kernel_and_correction");
  sph::update_pair_geometry(s, kernel_, opt_.gradient_correction);
  if (opt_.gradient_correction) sph::correct_gradients(s, use, {}, opt_.correction_floor);
}

}  // namespace talus::isph
