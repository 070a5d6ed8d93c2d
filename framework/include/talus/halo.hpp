#pragma once
/// The framework side of a distributed run (framework/src/distribution.cpp): which process owns which particle, the
/// ghost layer, migration and the refresh of ghost values. On one process every function here does nothing (or the
/// identity), so a serial run takes the same code path at no cost.
///
/// Layout of a process's particles: its owned particles first (cell-sorted), then the ghosts (ParticleSet::ghosts),
/// copies of other processes' particles within `radius` (kernel support + Verlet skin) of its own bounding box. Every
/// stage computes on all of them; a ghost's values are then replaced by its owner's (refresh) before the next stage
/// reads them, so an owned particle always sees a complete, current neighbourhood.
#include <functional>
#include <vector>

#include "talus/state.hpp"

namespace talus::halo {

/// More than one process.
inline bool distributed(const State& s) { return s.distribution && s.distribution->size() > 1; }

/// At a neighbour-list rebuild (collective). Drops the ghosts; hands particles added since the last call (a release
/// stage: every process adds the same ones) to one process each; migrates every owned particle to the process whose
/// region holds it, repartitioning (the module's partitioner, loads = neighbour counts) on the first call and when the
/// load imbalance exceeds Decomposition::imbalance_threshold; calls `sort` to order the owned particles (cell order);
/// appends the ghost layer of `radius`. Returns true when this process's owned particles changed (other rows).
bool redistribute(State& s, Real radius, const std::function<void()>& sort);

/// Ghost refresh (collective): every particle field of every ghost from its owner.
void refresh(State& s);

/// Ghost refresh of per-particle work arrays of the scheme's (resized to the particle count first; collective).
void refresh_rows(State& s, std::vector<double>& rows, std::size_t width);
template <class T>
void refresh(State& s, std::vector<T>& a);

/// Global reductions over processes (the identity on one).
double sum(const State& s, double v);
double max(const State& s, double v);
double min(const State& s, double v);

/// Global index of each local particle's row in a distributed matrix whose rows are the owned particles, numbered
/// process by process (ghosts get their owner's). Empty on one process.
std::vector<long long> global_rows(State& s);

/// Every process's owned particles, on every process, in rank order (the view of modules that are not distributed,
/// e.g. a scene's diagnostics), with the built-in fields (positions ... wall tags; no plug-in fields, no pairs); made
/// at most once per step (collective). On one process: the state itself.
const State& gathered(State& s);


}  // namespace talus::halo

// ------------------------------------------------------------------------------------------------ implementation
namespace talus::halo::detail {
template <class T>
constexpr std::size_t width() {
  if constexpr (std::is_same_v<T, Vec>) return kDim;
  else if constexpr (std::is_same_v<T, Mat>) return kDim * kDim;
  else return 1;
}
}  // namespace talus::halo::detail

template <class T>
void talus::halo::refresh(State& s, std::vector<T>& a) {
  if (!distributed(s)) return;
  if (a.size() != s.particles.size()) a.resize(s.particles.size());  // stale (e.g. from before a rebuild): every
                                                                     // process exchanges, or none
  constexpr std::size_t w = detail::width<T>();
  std::vector<double> rows(a.size() * w);
  for (std::size_t i = 0; i < a.size(); ++i) {
    if constexpr (w > 1)
      for (std::size_t k = 0; k < w; ++k) rows[i * w + k] = a[i].data()[k];
    else
      rows[i] = static_cast<double>(a[i]);
  }
  refresh_rows(s, rows, w);
  for (std::size_t i = s.particles.owned(); i < a.size(); ++i) {
    if constexpr (w > 1)
      for (std::size_t k = 0; k < w; ++k) a[i].data()[k] = rows[i * w + k];
    else
      a[i] = static_cast<T>(rows[i]);
  }
}
