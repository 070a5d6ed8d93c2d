#pragma once
/// Small geometry helpers for scene plug-ins: lattice filling and a robust front position.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "talus/state.hpp"

namespace talus::geometry {

/// Fill the rectangle [lo, hi] with a square lattice of spacing dx, particles at cell centres (lo + (i + 1/2) dx),
/// mass rho0 dx^2, at rest. Returns the number added. The rectangle's sides should be multiples of dx.
/// Bytes of memory one particle costs a run (its fields, its neighbour pairs and its rows of the solvers' matrices;
/// measured 6.2 KB per particle on a column collapse, with a margin).
inline constexpr double kBytesPerParticle = 8192.0;
/// Refuses (InputError) to make `more` particles besides those in `ps` when the run would not fit in the memory this
/// machine has available (MemAvailable), or when the count is not a finite number; `what` names them in the message.
void check_particle_budget(const ParticleSet& ps, double more, const std::string& what);

inline std::size_t fill_rectangle(ParticleSet& ps, const Vec& lo, const Vec& hi, Real dx, Real rho0,
                                  Kind kind = Kind::material) {
  check_particle_budget(ps, std::round((hi[0] - lo[0]) / dx) * std::round((hi[1] - lo[1]) / dx),
                        "a rectangle of " + std::to_string(hi[0] - lo[0]) + " m by " + std::to_string(hi[1] - lo[1]) +
                            " m at spacing " + std::to_string(dx) + " m");
  const long nx = std::lround((hi[0] - lo[0]) / dx), ny = std::lround((hi[1] - lo[1]) / dx);
  std::size_t added = 0;
  for (long j = 0; j < ny; ++j)
    for (long i = 0; i < nx; ++i) {
      ps.add(Vec(lo[0] + (i + 0.5) * dx, lo[1] + (j + 0.5) * dx), Vec::Zero(), rho0 * dx * dx, rho0, kind);
      ++added;
    }
  return added;
}

/// Displace particles [first, last) of `ps` by uniform random amounts in [-amplitude, amplitude] per axis, drawn
/// from std::mt19937_64 seeded with `seed` (x then y for each particle): another realisation of the same lattice.
inline void perturb(ParticleSet& ps, std::size_t first, std::size_t last, Real amplitude, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<Real> u(-amplitude, amplitude);
  for (std::size_t i = first; i < last; ++i) {
    const Real ux = u(rng), uy = u(rng);
    ps.x[i] += Vec(ux, uy);
  }
}

/// Front position along axis `axis`: the largest coordinate of the material particles that belong to the flow, plus
/// half a spacing (the particle stands for a cell of width dx). Detached grains are skipped: walking from the
/// foremost particle backwards along the axis, a group of at most `strays` particles that is separated from
/// everything behind it by a gap wider than the kernel support 2h (so that it cannot interact with the flow) is
/// discarded, however many such groups there are; the first larger or connected group defines the front. A jet or
/// a tongue of more than `strays` particles counts. Returns NaN if there is no material.
inline Real front_position(const State& s, int axis = 0, std::size_t strays = 3) {
  std::vector<Real> c;
  c.reserve(s.particles.size());
  for (std::size_t i = 0; i < s.particles.size(); ++i)
    if (is_material(s.particles.kind[i])) c.push_back(s.particles.x[i][axis]);
  if (c.empty()) return std::numeric_limits<Real>::quiet_NaN();
  const Real gap = 2.0 * s.h;
  // The walk reads the coordinates from the largest down, only until the bulk: sort the k largest (O(N log k), not
  // a full sort at every step), and twice as many whenever the walk reaches the end of the sorted part.
  for (std::size_t k = std::min<std::size_t>(c.size(), 64);; k = std::min(c.size(), 2 * k)) {
    std::partial_sort(c.begin(), c.begin() + static_cast<std::ptrdiff_t>(k), c.end(), std::greater<Real>());
    const bool sorted = k == c.size();
    std::size_t i = 0;
    bool more = false;
    while (i + 1 < c.size()) {
      std::size_t j = i;  // the group c[i..j]: consecutive coordinates no more than `gap` apart
      while (j + 1 < c.size() && (sorted || j + 1 < k) && c[j] - c[j + 1] <= gap) ++j;
      if (!sorted && j + 1 < c.size() && j + 1 >= k) {  // the group may go on beyond the sorted part
        more = true;
        break;
      }
      if (j + 1 == c.size() || j - i + 1 > strays) break;  // the bulk, or a group too large to be strays
      i = j + 1;
    }
    if (!more) return c[i] + 0.5 * s.dx;
  }
}

/// The material particles connected to the base (the bed line, axis 1 = base): those within `radius` of it, and
/// every material particle within `radius` of a connected one (chains of neighbours; radius = the kernel support 2h:
/// a grain or a group farther than that from the rest cannot interact with it). 1 = connected. O(N) on a cell grid.
inline std::vector<std::uint8_t> connected_to_base(const State& s, Real base, Real radius) {
  const auto& ps = s.particles;
  const std::size_t n = ps.size();
  std::vector<std::uint8_t> in(n, 0);
  Vec lo = Vec::Constant(std::numeric_limits<Real>::infinity()), hi = -lo;
  for (std::size_t i = 0; i < n; ++i)
    if (is_material(ps.kind[i])) lo = lo.cwiseMin(ps.x[i]), hi = hi.cwiseMax(ps.x[i]);
  if (!(hi[0] >= lo[0])) return in;
  const long nx = static_cast<long>((hi[0] - lo[0]) / radius) + 1, ny = static_cast<long>((hi[1] - lo[1]) / radius) + 1;
  const auto cell = [&](const Vec& x) {
    return std::make_pair(static_cast<long>((x[0] - lo[0]) / radius), static_cast<long>((x[1] - lo[1]) / radius));
  };
  std::vector<std::vector<std::size_t>> cells(static_cast<std::size_t>(nx * ny));
  std::vector<std::size_t> stack;
  for (std::size_t i = 0; i < n; ++i) {
    if (!is_material(ps.kind[i])) continue;
    const auto [cx, cy] = cell(ps.x[i]);
    cells[static_cast<std::size_t>(cy * nx + cx)].push_back(i);
    if (ps.x[i][1] - base <= radius) in[i] = 1, stack.push_back(i);
  }
  const Real r2 = radius * radius;
  while (!stack.empty()) {
    const std::size_t i = stack.back();
    stack.pop_back();
    const auto [cx, cy] = cell(ps.x[i]);
    for (long y = std::max(0L, cy - 1); y <= std::min(ny - 1, cy + 1); ++y)
      for (long x = std::max(0L, cx - 1); x <= std::min(nx - 1, cx + 1); ++x)
        for (std::size_t j : cells[static_cast<std::size_t>(y * nx + x)])
          if (!in[j] && (ps.x[j] - ps.x[i]).squaredNorm() <= r2) in[j] = 1, stack.push_back(j);
  }
  return in;
}

/// Deposit surface along axis 0: in bins [x0 + b dx, x0 + (b + 1) dx), b = 0 .. bins - 1, the height (axis 1) of the
/// highest material particle plus half a spacing, 0 where a bin holds no particle. Particles outside [x_lo, x_hi]
/// (the strays beyond the fronts, e.g. x_hi = front_position(s, 0, strays)) and, when `keep` is given, those with
/// keep[i] == 0 (e.g. not connected_to_base: grains detached above the deposit) are left out; out-of-range bins clamp
/// to the first or last. A bin that holds one particle counts: in a disordered layer two or three particles deep a
/// bin of width dx often holds a single particle centre, and reading it as empty would cut a hole of the layer's
/// height into the surface.
inline std::vector<Real> surface_heights(const State& s, Real x0, long bins, Real x_lo, Real x_hi,
                                         const std::vector<std::uint8_t>* keep = nullptr) {
  std::vector<Real> top(static_cast<std::size_t>(std::max<long>(bins, 0)), 0.0);
  if (top.empty()) return top;
  for (std::size_t i = 0; i < s.particles.size(); ++i) {
    if (!is_material(s.particles.kind[i]) || (keep && !(*keep)[i])) continue;
    const Real x = s.particles.x[i][0];
    if (!(x <= x_hi && x >= x_lo)) continue;
    const long b = std::clamp<long>(static_cast<long>(std::floor((x - x0) / s.dx)), 0, bins - 1);
    Real& t = top[static_cast<std::size_t>(b)];
    t = std::max(t, s.particles.x[i][1] + 0.5 * s.dx);
  }
  return top;
}

}  // namespace talus::geometry
