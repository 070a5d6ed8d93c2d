#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "talus/halo.hpp"

namespace talus::halo {

double sum(const State& s, double v) {
  if (s.distribution) s.distribution->sum({&v, 1});
  return v;
}
double max(const State& s, double v) {
  if (s.distribution) s.distribution->max({&v, 1});
  return v;
}
double min(const State& s, double v) {
  if (s.distribution) s.distribution->min({&v, 1});
  return v;
}

namespace {

/// Adds the wall time of its scope to a counter.
struct Timer {
  double& total;
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
  ~Timer() { total += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); }
};

/// Distance from x to the box along each axis (minimum image on periodic axes), as a squared length.
Real box_distance2(const Domain& domain, const Box& b, const Vec& x) {
  Real d2 = 0.0;
  for (int k = 0; k < kDim; ++k) {
    const Real centre = 0.5 * (b.lower[k] + b.upper[k]), half = 0.5 * (b.upper[k] - b.lower[k]);
    Real dc = x[k] - centre;
    if (domain.periodic[k]) {
      const Real L = domain.upper[k] - domain.lower[k];
      dc -= L * std::round(dc / L);
    }
    const Real out = std::max(Real(0), std::abs(dc) - half);
    d2 += out * out;
  }
  return d2;
}

/// Bounding box of the owned particles of every process (an empty process gets an inverted box).
std::vector<Box> owned_boxes(const State& s) {
  const auto& ps = s.particles;
  const Real inf = std::numeric_limits<Real>::infinity();
  std::vector<double> mine(2 * kDim);
  for (int k = 0; k < kDim; ++k) mine[k] = inf, mine[kDim + k] = -inf;
  for (std::size_t i = 0; i < ps.owned(); ++i)
    for (int k = 0; k < kDim; ++k) mine[k] = std::min(mine[k], ps.x[i][k]), mine[kDim + k] = std::max(mine[kDim + k], ps.x[i][k]);
  std::vector<std::size_t> counts;
  const std::vector<double> all = s.distribution->all_gather(mine, 2 * kDim, counts);
  std::vector<Box> boxes(counts.size());
  for (std::size_t r = 0; r < boxes.size(); ++r)
    for (int k = 0; k < kDim; ++k) boxes[r].lower[k] = all[r * 2 * kDim + k], boxes[r].upper[k] = all[r * 2 * kDim + kDim + k];
  return boxes;
}

/// Send the owned particles with dest[i] != rank to their process; append what arrives.
std::size_t migrate(State& s, const std::vector<int>& dest) {
  auto& ps = s.particles;
  const int me = s.distribution->rank();
  std::vector<Index> leaving;
  std::vector<int> to;
  std::vector<std::uint8_t> keep(ps.size(), 1);
  for (std::size_t i = 0; i < dest.size(); ++i)
    if (dest[i] != me) leaving.push_back(static_cast<Index>(i)), to.push_back(dest[i]), keep[i] = 0;
  std::vector<double> rows;
  ps.pack(leaving, rows);
  const std::vector<double> arrived = s.distribution->send(rows, ps.record_width(), to);
  ps.compact(keep);
  ps.append_records(arrived);
  return leaving.size();
}

}  // namespace

void redistribute(State& s, Real radius, const std::function<void()>& sort) {
  if (!distributed(s)) return sort();
  auto& ps = s.particles;
  auto& dec = s.decomposition;
  const Timer timer{dec.redistribute_seconds};
  Distribution& dist = *s.distribution;
  const int me = dist.rank(), np = dist.size();
  ++dec.rebuilds;
  // drop the ghosts; on the first call every process holds the whole scene and keeps a block of it. Loads: 1 + the
  // neighbour count of the last list (the cost of a particle's rows), 1 where there is none yet.
  const bool first = dec.regions.empty();
  const bool have_pairs = !first && s.pairs.n() == ps.size();
  std::vector<Real> load;
  {
    std::vector<std::uint8_t> keep(ps.size());
    for (std::size_t i = 0; i < ps.size(); ++i) {
      keep[i] = first ? i * static_cast<std::size_t>(np) / ps.size() == static_cast<std::size_t>(me) : i < ps.owned();
      if (keep[i])
        load.push_back(1.0 + (have_pairs ? static_cast<Real>(s.pairs.offset[i + 1] - s.pairs.offset[i]) : 0.0));
    }
    ps.ghosts = 0;
    ps.compact(keep);
  }
  dec.planned = false;
  // repartition, or migrate to the regions of the last partition
  double loads[2] = {0.0, 0.0};
  for (Real l : load) loads[0] += l;
  loads[1] = loads[0];
  dist.sum({&loads[0], 1});
  dist.max({&loads[1], 1});
  dec.imbalance = loads[0] > 0 ? loads[1] / (loads[0] / np) : 1.0;
  std::vector<int> dest(ps.owned(), me);
  const bool repartition = dec.regions.empty() || dec.imbalance > dec.imbalance_threshold;
  if (repartition) {
    dest = dist.partition(std::span<const Vec>(ps.x.data(), ps.owned()), load);
    ++dec.repartitions;
  } else {
    for (std::size_t i = 0; i < ps.owned(); ++i) {
      if (box_distance2(s.domain, dec.regions[static_cast<std::size_t>(me)], ps.x[i]) == 0.0) continue;
      for (int r = 0; r < np; ++r)
        if (box_distance2(s.domain, dec.regions[static_cast<std::size_t>(r)], ps.x[i]) == 0.0) {
          dest[i] = r;
          break;
        }
    }
  }
  double moved = static_cast<double>(migrate(s, dest));
  dist.sum({&moved, 1});
  dec.migrated += static_cast<std::size_t>(moved);
  if (repartition) dec.regions = owned_boxes(s);
  sort();
  // the ghost layer: every owned particle within `radius` of another process's bounding box goes there as a ghost
  const std::vector<Box> boxes = owned_boxes(s);
  std::vector<std::pair<int, Index>> sends;
  const Real r2 = radius * radius;
  for (std::size_t i = 0; i < ps.owned(); ++i)
    for (int r = 0; r < np; ++r)
      if (r != me && boxes[static_cast<std::size_t>(r)].lower[0] <= boxes[static_cast<std::size_t>(r)].upper[0] &&
          box_distance2(s.domain, boxes[static_cast<std::size_t>(r)], ps.x[i]) < r2)
        sends.emplace_back(r, static_cast<Index>(i));
  std::stable_sort(sends.begin(), sends.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<int> to(sends.size());
  dec.ghost_source.resize(sends.size());
  for (std::size_t k = 0; k < sends.size(); ++k) to[k] = sends[k].first, dec.ghost_source[k] = sends[k].second;
  const std::size_t incoming = dist.plan(to);
  const std::size_t width = ps.record_width();
  dec.send_buffer.clear();
  ps.pack(dec.ghost_source, dec.send_buffer);
  std::vector<double> received(incoming * width);
  dist.exchange(dec.send_buffer, width, received);
  ps.append_records(received);
  ps.ghosts = incoming;
  dec.planned = true;
  dec.ghost_ratio_sum += ps.owned() ? static_cast<double>(ps.ghosts) / static_cast<double>(ps.owned()) : 0.0;
}

void exchange_ghost_rows(State& s, std::size_t width) {
  auto& dec = s.decomposition;
  if (!dec.planned) throw std::logic_error("halo::refresh: no ghost plan (the particles changed since the last rebuild)");
  const Timer timer{dec.refresh_seconds};
  dec.receive_buffer.resize(s.particles.ghosts * width);
  s.distribution->exchange(dec.send_buffer, width, dec.receive_buffer);
  dec.refresh_bytes += 8.0 * static_cast<double>(dec.receive_buffer.size());
}

void refresh(State& s) {
  if (!distributed(s)) return;
  auto& ps = s.particles;
  auto& dec = s.decomposition;
  dec.send_buffer.clear();
  ps.pack(dec.ghost_source, dec.send_buffer);
  exchange_ghost_rows(s, ps.record_width());
  ps.write_records(dec.receive_buffer, ps.owned());
  ++dec.refreshes;
}

std::vector<long long> global_rows(State& s) {
  if (!distributed(s)) return {};
  const auto& ps = s.particles;
  const int np = s.distribution->size(), me = s.distribution->rank();
  std::vector<double> counts(static_cast<std::size_t>(np), 0.0);
  counts[static_cast<std::size_t>(me)] = static_cast<double>(ps.owned());
  s.distribution->sum(counts);
  const auto first = static_cast<long long>(std::accumulate(counts.begin(), counts.begin() + me, 0.0));
  std::vector<double> g(ps.size(), -1.0);
  for (std::size_t i = 0; i < ps.owned(); ++i) g[i] = static_cast<double>(first + static_cast<long long>(i));
  refresh(s, g);
  return {g.begin(), g.end()};
}

const State& gathered(State& s) {
  if (!distributed(s)) return s;
  auto& dec = s.decomposition;
  if (dec.gathered && dec.gathered_step == s.step) return *dec.gathered;
  const Timer timer{dec.gather_seconds};
  const auto& ps = s.particles;
  std::vector<Index> mine(ps.owned());
  std::iota(mine.begin(), mine.end(), Index(0));
  std::vector<double> rows;
  ps.pack(mine, rows, false);  // the built-in fields (what scenes read), not the plug-ins' extra fields
  std::vector<std::size_t> counts;
  const std::vector<double> all = s.distribution->all_gather(rows, ps.record_width(false), counts);
  if (!dec.gathered) dec.gathered = std::make_shared<State>();
  State* g = dec.gathered.get();  // reused: its arrays keep their capacity from step to step
  g->particles.compact(std::vector<std::uint8_t>(g->particles.size(), 0));
  g->particles.append_records(all, false);
  g->domain = s.domain, g->dx = s.dx, g->h = s.h, g->rho0 = s.rho0, g->gravity = s.gravity;
  g->time = s.time, g->dt = s.dt, g->step = s.step;
  dec.gathered_step = s.step;
  return *dec.gathered;
}

}  // namespace talus::halo
