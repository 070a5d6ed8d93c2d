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

/// At a neighbour-list rebuild (collective). Drops the ghosts (on the first call, when every process holds the whole
/// scene, it keeps a block of it); migrates every owned particle to the process whose region holds it, repartitioning
/// (the module's partitioner, loads = 1 + neighbour count) on the first call and when the load imbalance exceeds
/// Decomposition::imbalance_threshold; calls `sort` to order the owned particles (cell order); appends the ghost
/// layer of `radius`. On one process it only calls `sort`.
void redistribute(State& s, Real radius, const std::function<void()>& sort);

/// Ghost refresh (collective): every particle field of every ghost from its owner.
void refresh(State& s);

/// Ghost refresh of a per-particle array (resized to the particle count first; collective).
template <class T>
void refresh(State& s, std::vector<T>& a);
/// The exchange under both: Decomposition::send_buffer holds the ghost sources' rows (`width` doubles each, plan
/// order); receive_buffer gets the ghosts' rows.
void exchange_ghost_rows(State& s, std::size_t width);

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
template <class T>
void talus::halo::refresh(State& s, std::vector<T>& a) {
  if (!distributed(s)) return;
  auto& dec = s.decomposition;
  const std::size_t owned = s.particles.owned();
  a.resize(s.particles.size());
  constexpr std::size_t w = field_components<T>();
  auto put = [](const T& v, double* out) {
    if constexpr (w > 1) std::copy_n(v.data(), w, out);
    else *out = static_cast<double>(v);
  };
  auto take = [](const double* in, T& v) {
    if constexpr (w > 1) std::copy_n(in, w, v.data());
    else v = static_cast<T>(*in);
  };
  dec.send_buffer.resize(dec.ghost_source.size() * w);
  for (std::size_t k = 0; k < dec.ghost_source.size(); ++k) put(a[dec.ghost_source[k]], &dec.send_buffer[k * w]);
  exchange_ghost_rows(s, w);
  for (std::size_t g = 0; g < s.particles.ghosts; ++g) take(&dec.receive_buffer[g * w], a[owned + g]);
}
