/// Cell-linked neighbour search (see neighbours.hpp).
///
/// The grid: on every axis the extent upper - lower is split into nc >= 1 equal cells whose size is at least the
/// requested size (slightly more, so that round-off in the cell index can never hide a pair). Cells are numbered
/// row-major with x fastest: cell = ix + nx * iy. On a non-periodic axis a particle outside [lower, upper] is clamped
/// into the first or last cell, which is correct because an edge cell only has neighbours on one side. On a periodic
/// axis the index wraps; when the axis has fewer than 3 cells the stencil -1, 0, +1 would visit a cell twice, so the
/// distinct cells are visited once each. A period shorter than 2 x radius is rejected: the minimum image would no
/// longer be the only image within the cut-off.
#include "talus/neighbours.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <string>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace talus {
namespace {

/// Relative margin added to the cell size so that a pair at distance just below the cut-off can never be two cells
/// apart because of round-off in (x - lower) / cell.
constexpr Real kCellMargin = 1e-9;

/// Upper bound on the number of cells (memory and the O(cells) sweep of the counting sort): at least this many cells
/// are allowed, or 4 per particle. Beyond it the cells are made larger, which is still correct (cell >= radius).
constexpr std::size_t kMinCellCap = std::size_t{1} << 20;

struct Grid {
  std::array<std::int64_t, kDim> n{};  ///< cells per axis
  Vec size = Vec::Zero();              ///< cell size per axis [m]
  Vec lower = Vec::Zero();
  Vec length = Vec::Zero();  ///< upper - lower [m]
  std::array<bool, kDim> periodic{};
  std::size_t cells() const {
    std::size_t c = 1;
    for (int k = 0; k < kDim; ++k) c *= static_cast<std::size_t>(n[k]);
    return c;
  }
  /// Cell coordinate of x along axis k (wrapped on periodic axes, clamped on the others).
  std::int64_t coordinate(const Vec& x, int k) const {
    Real t = x[k] - lower[k];
    if (periodic[k]) t -= length[k] * std::floor(t / length[k]);
    t = std::floor(t / size[k]);
    if (!(t >= 0.0)) return 0;  // also NaN
    if (t >= static_cast<Real>(n[k] - 1)) return n[k] - 1;
    return static_cast<std::int64_t>(t);
  }
  std::size_t cell(const Vec& x) const {
    std::size_t c = 0;
    for (int k = kDim - 1; k >= 0; --k)
      c = c * static_cast<std::size_t>(n[k]) + static_cast<std::size_t>(coordinate(x, k));
    return c;
  }
};

std::string axis_name(int k) { return std::string(1, static_cast<char>('x' + k)); }

void check_inputs(std::size_t n, const Domain& domain, Real radius, const char* what) {
  if (!(radius > 0.0) || !std::isfinite(radius))
    throw std::invalid_argument(std::string(what) + ": the cut-off radius must be positive and finite, got " +
                                std::to_string(radius));
  if (n > static_cast<std::size_t>(std::numeric_limits<Index>::max()))
    throw std::invalid_argument(std::string(what) + ": too many particles for the 32-bit particle index");
  for (int k = 0; k < kDim; ++k) {
    const Real length = domain.upper[k] - domain.lower[k];
    if (!(length > 0.0) || !std::isfinite(length)) {
      std::ostringstream os;
      os << what << ": the domain must have upper > lower on every axis, got " << axis_name(k) << " in ["
         << domain.lower[k] << ", " << domain.upper[k] << "]";
      throw std::invalid_argument(os.str());
    }
    if (domain.periodic[k] && length < 2.0 * radius) {
      std::ostringstream os;
      os << what << ": the period along " << axis_name(k) << " (" << length
         << " m) is shorter than twice the cut-off radius (2 x " << radius
         << " m); the minimum image would not be the only image within the cut-off";
      throw std::invalid_argument(os.str());
    }
  }
}

Grid make_grid(std::size_t particles, const Domain& domain, Real cell_size) {
  Grid g;
  g.lower = domain.lower;
  g.length = domain.upper - domain.lower;
  g.periodic = domain.periodic;
  const Real want = cell_size * (1.0 + kCellMargin);
  double total = 1.0;
  for (int k = 0; k < kDim; ++k) {
    const Real nc = std::floor(g.length[k] / want);
    g.n[k] = nc >= 1.0 ? static_cast<std::int64_t>(std::min<Real>(nc, 1e9)) : 1;
    total *= static_cast<double>(g.n[k]);
  }
  const double cap = static_cast<double>(std::max(kMinCellCap, 4 * particles));
  if (total > cap) {
    const double shrink = std::pow(total / cap, 1.0 / kDim);
    for (int k = 0; k < kDim; ++k)
      g.n[k] = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::floor(static_cast<double>(g.n[k]) / shrink)));
  }
  for (int k = 0; k < kDim; ++k) g.size[k] = g.length[k] / static_cast<Real>(g.n[k]);
  return g;
}

/// Stable counting sort of particles by cell: particles of cell c are items[start[c] .. start[c+1]), ascending.
void sort_by_cell(std::span<const std::size_t> cell_of, std::size_t cells, std::vector<std::size_t>& start,
                  std::vector<Index>& items) {
  start.assign(cells + 1, 0);
  for (const std::size_t c : cell_of) ++start[c + 1];
  std::partial_sum(start.begin(), start.end(), start.begin());
  items.resize(cell_of.size());
  // start[c] is used as cell c's write cursor (it ends at the start of cell c + 1), then shifted back by one cell:
  // no second array of the grid's size
  for (std::size_t i = 0; i < cell_of.size(); ++i) items[start[cell_of[i]]++] = static_cast<Index>(i);
  std::copy_backward(start.begin(), start.end() - 1, start.end());
  start[0] = 0;
}

/// The distinct cell coordinates around c along one axis (at most 3).
struct AxisStencil {
  std::array<std::int64_t, 3> c{};
  int size = 0;
};

AxisStencil axis_stencil(const Grid& g, int k, std::int64_t c) {
  AxisStencil s;
  const std::int64_t n = g.n[k];
  if (g.periodic[k] && n < 3) {
    for (std::int64_t i = 0; i < n; ++i) s.c[s.size++] = i;
    return s;
  }
  for (std::int64_t d = -1; d <= 1; ++d) {
    std::int64_t i = c + d;
    if (g.periodic[k])
      i = (i + n) % n;
    else if (i < 0 || i >= n)
      continue;
    s.c[s.size++] = i;
  }
  return s;
}

/// Call f(b) for every particle b in the cells around x. Written for kDim == 2. The cells of one grid row that are
/// adjacent in x are adjacent in the cell numbering, so their particles form one contiguous range of `items`.
template <class F>
void for_each_candidate(const Grid& g, const std::vector<std::size_t>& start, const std::vector<Index>& items,
                        const Vec& x, F&& f) {
  static_assert(kDim == 2, "the cell stencil is written for 2D");
  const AxisStencil sx = axis_stencil(g, 0, g.coordinate(x, 0));
  const AxisStencil sy = axis_stencil(g, 1, g.coordinate(x, 1));
  const auto nx = static_cast<std::size_t>(g.n[0]);
  for (int iy = 0; iy < sy.size; ++iy) {
    const std::size_t row = nx * static_cast<std::size_t>(sy.c[iy]);
    int ix = 0;
    while (ix < sx.size) {
      // a run of consecutive cell coordinates (periodic wrap-around breaks a run)
      int end = ix + 1;
      while (end < sx.size && sx.c[end] == sx.c[end - 1] + 1) ++end;
      const std::size_t c0 = static_cast<std::size_t>(sx.c[ix]) + row;
      const std::size_t c1 = static_cast<std::size_t>(sx.c[end - 1]) + row + 1;
      for (std::size_t q = start[c0]; q < start[c1]; ++q) f(items[q]);
      ix = end;
    }
  }
}

/// A neighbour found by the cell search, with its minimum-image x_ab.
struct Candidate {
  Index b;
  Vec d;
};

void resize_pairs(PairList& pairs, std::size_t np) {
  pairs.j.resize(np);
  pairs.xab.resize(np);
  pairs.r.resize(np);
  pairs.W.resize(np);
  pairs.dWdr.resize(np);
  pairs.gradW.resize(np);
  pairs.gradW_c.resize(np);
}

/// Fill xab and r from j and size the per-pair arrays.
void finish_pairs(std::span<const Vec> x, const Domain& domain, PairList& pairs) {
  resize_pairs(pairs, pairs.pairs());
  const auto n = static_cast<std::ptrdiff_t>(x.size());
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t a = 0; a < n; ++a)
    for (std::size_t p = pairs.offset[a]; p < pairs.offset[a + 1]; ++p) {
      pairs.xab[p] = domain.difference(x[a], x[pairs.j[p]]);
      pairs.r[p] = pairs.xab[p].norm();
    }
}

}  // namespace

std::vector<Index> NeighbourSearch::cell_order(std::span<const Vec> x, const Domain& domain, Real cell_size) const {
  check_inputs(x.size(), domain, cell_size, "NeighbourSearch::cell_order");
  const Grid g = make_grid(x.size(), domain, cell_size);
  std::vector<std::size_t> cell_of(x.size());
  const auto n = static_cast<std::ptrdiff_t>(x.size());
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t i = 0; i < n; ++i) cell_of[i] = g.cell(x[i]);
  std::vector<std::size_t> start;
  std::vector<Index> perm;
  sort_by_cell(cell_of, g.cells(), start, perm);
  return perm;
}

void NeighbourSearch::build(std::span<const Vec> x, const Domain& domain, Real radius, PairList& pairs) {
  check_inputs(x.size(), domain, radius, "NeighbourSearch::build");
  const Grid g = make_grid(x.size(), domain, radius);
  const auto n = static_cast<std::ptrdiff_t>(x.size());
  const Real r2 = radius * radius;

  std::vector<std::size_t> cell_of(x.size());
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t i = 0; i < n; ++i) cell_of[i] = g.cell(x[i]);
  sort_by_cell(cell_of, g.cells(), cell_start_, cell_particles_);
  // non-periodic domains read the candidates from a cell-ordered copy of the positions (periodic ones need the
  // minimum image of every pair and go through Domain::difference)
  const bool periodic = std::any_of(domain.periodic.begin(), domain.periodic.end(), [](bool p) { return p; });
  if (!periodic) {
    cell_x_.resize(x.size());
    cell_y_.resize(x.size());
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t q = 0; q < n; ++q) {
      cell_x_[q] = x[cell_particles_[q]][0];
      cell_y_[q] = x[cell_particles_[q]][1];
    }
  }

  // One pass over the particles: every thread gathers the rows of a contiguous block of particles into its own buffer
  // (neighbour index and minimum-image x_ab, each row sorted by neighbour index), then copies the block into the CSR
  // arrays once the row offsets are known. Each distance is computed once. The buffers are sized from the previous
  // list's neighbours per particle (a Verlet list is rebuilt with a similar neighbourhood).
  const double per_particle = pairs.n() > 0 ? static_cast<double>(pairs.pairs()) / static_cast<double>(pairs.n()) : 0.0;
  pairs.offset.assign(x.size() + 1, 0);
  std::vector<std::vector<Candidate>> local;
#pragma omp parallel
  {
    int threads = 1, t = 0;
#ifdef _OPENMP
    threads = omp_get_num_threads();
    t = omp_get_thread_num();
#endif
#pragma omp single
    local.resize(static_cast<std::size_t>(threads));
    const std::ptrdiff_t a0 = n * t / threads, a1 = n * (t + 1) / threads;
    std::vector<Candidate>& buf = local[static_cast<std::size_t>(t)];
    std::vector<std::uint32_t> hits(256);  // candidate slots within the cut-off, one particle at a time
    buf.reserve(static_cast<std::size_t>(1.1 * per_particle * static_cast<double>(a1 - a0)));
    const auto by_index = [](const Candidate& u, const Candidate& v) { return u.b < v.b; };
    for (std::ptrdiff_t a = a0; a < a1; ++a) {
      const std::size_t row = buf.size();
      const Vec xa = x[a];
      if (periodic)
        for_each_candidate(g, cell_start_, cell_particles_, xa, [&](Index b) {
          if (b == static_cast<Index>(a)) return;
          const Vec d = domain.difference(xa, x[b]);
          if (d.squaredNorm() < r2) buf.push_back({b, d});
        });
      else {
        // non-periodic: the candidates of each stencil row are one contiguous range of the cell-ordered copy of
        // the positions; every candidate is written, the counter only advances for those within the cut-off
        // (no unpredictable branch)
        const AxisStencil sx = axis_stencil(g, 0, g.coordinate(xa, 0));
        const AxisStencil sy = axis_stencil(g, 1, g.coordinate(xa, 1));
        const auto nx = static_cast<std::size_t>(g.n[0]);
        std::size_t k = 0;
        for (int iy = 0; iy < sy.size; ++iy) {
          const std::size_t rowc = nx * static_cast<std::size_t>(sy.c[iy]);
          const std::size_t q0 = cell_start_[static_cast<std::size_t>(sx.c[0]) + rowc];
          const std::size_t q1 = cell_start_[static_cast<std::size_t>(sx.c[sx.size - 1]) + rowc + 1];
          if (hits.size() < k + (q1 - q0)) hits.resize(2 * (k + (q1 - q0)));
          for (std::size_t q = q0; q < q1; ++q) {
            const Real dxx = xa[0] - cell_x_[q], dyy = xa[1] - cell_y_[q];
            hits[k] = static_cast<std::uint32_t>(q);
            k += dxx * dxx + dyy * dyy < r2;
          }
        }
        for (std::size_t h = 0; h < k; ++h) {
          const std::size_t q = hits[h];
          const Index b = cell_particles_[q];
          if (b != static_cast<Index>(a)) buf.push_back({b, Vec(xa[0] - cell_x_[q], xa[1] - cell_y_[q])});
        }
      }
      // cell-sorted particles come out (nearly) in index order already
      const auto first = buf.begin() + static_cast<std::ptrdiff_t>(row);
      if (!std::is_sorted(first, buf.end(), by_index)) std::sort(first, buf.end(), by_index);
      pairs.offset[a + 1] = buf.size() - row;
    }
#pragma omp barrier
#pragma omp single
    {
      std::partial_sum(pairs.offset.begin(), pairs.offset.end(), pairs.offset.begin());
      resize_pairs(pairs, pairs.offset.back());
    }
    std::size_t p = pairs.offset[a0];
    for (const Candidate& c : buf) {
      pairs.j[p] = c.b;
      pairs.xab[p] = c.d;
      pairs.r[p] = c.d.norm();
      ++p;
    }
  }
  ++graph_id_;
}

void NeighbourSearch::build_brute_force(std::span<const Vec> x, const Domain& domain, Real radius, PairList& pairs) {
  check_inputs(x.size(), domain, radius, "NeighbourSearch::build_brute_force");
  const auto n = static_cast<std::ptrdiff_t>(x.size());
  const Real r2 = radius * radius;
  pairs.offset.assign(x.size() + 1, 0);
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t a = 0; a < n; ++a) {
    std::size_t count = 0;
    for (std::ptrdiff_t b = 0; b < n; ++b)
      if (b != a && domain.difference(x[a], x[b]).squaredNorm() < r2) ++count;
    pairs.offset[a + 1] = count;
  }
  std::partial_sum(pairs.offset.begin(), pairs.offset.end(), pairs.offset.begin());
  pairs.j.resize(pairs.offset.back());
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t a = 0; a < n; ++a) {
    std::size_t p = pairs.offset[a];
    for (std::ptrdiff_t b = 0; b < n; ++b)
      if (b != a && domain.difference(x[a], x[b]).squaredNorm() < r2) pairs.j[p++] = static_cast<Index>(b);
  }
  finish_pairs(x, domain, pairs);
}

}  // namespace talus
