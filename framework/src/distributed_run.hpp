#pragma once
// The driver's part of a distributed run (docs/distributed.md): what it refuses, its summary block, its frames.
#include <nlohmann/json.hpp>

#include "talus/input.hpp"
#include "talus/output.hpp"
#include "talus/pressure_solver.hpp"
#include "talus/registry.hpp"
#include "talus/scheme.hpp"
#include "talus/state.hpp"

namespace talus::detail {

/// What a run over several processes needs of its modules and options: InputError naming the alternatives.
void check_distributable(const SceneInput& input, const Registry& registry, const PressureSolver& solver,
                         const Scheme& scheme, bool resume, const State& s);

/// summary.json "distribution": processes, imbalance, repartitions, migrations and, per process, owned and ghost
/// particles, ghost traffic and the wall time of the exchanges (collective).
nlohmann::json distribution_json(const State& s);

/// A VTK frame: one .vtu on one process; over several, each process's piece of its owned particles and rank 0's
/// .pvtu (collective).
void write_frame(VtkSeries& vtk, const State& s);

}  // namespace talus::detail
