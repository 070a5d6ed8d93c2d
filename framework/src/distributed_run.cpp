#include "distributed_run.hpp"

#include <algorithm>

#include "talus/halo.hpp"
#include "talus/params.hpp"

namespace talus::detail {

using json = nlohmann::json;

namespace {
/// A pressure solver of that name with its defaults (nullptr if it cannot be made so).
std::unique_ptr<PressureSolver> default_solver(const Registry& registry, const std::string& type) {
  try {
    ParamDecl d;
    registry.find(PressureSolver::family, type).declare(d);
    Params vp = SceneInput::parse("{}", "defaults").validate("pressure_solver", d, true);
    return registry.create<PressureSolver>(type, vp);
  } catch (const std::exception&) {
    return nullptr;
  }
}
}  // namespace

void check_distributable(const SceneInput& input, const Registry& registry, const PressureSolver& solver,
                         const Scheme& scheme, bool resume, const State& s) {
  const std::string where = " in a distributed run (" + std::to_string(s.distribution->size()) + " processes)";
  if (!solver.solves_distributed_systems()) {
    std::string names;
    for (const RegistryEntry* e : registry.entries(PressureSolver::family))
      if (auto probe = default_solver(registry, e->name); probe && probe->solves_distributed_systems())
        names += (names.empty() ? "" : ", ") + e->name;
    throw InputError(input.file() + ": pressure_solver.type = " + solver.name() + " solves on one process only" +
                     where + "; use " + (names.empty() ? "a distributed solver" : names) +
                     " (e.g. --set pressure_solver.type=belos --set pressure_solver.preconditioner=MueLu)");
  }
  if (scheme.name() != "isph")
    throw InputError(input.file() + ": scheme.type = " + scheme.name() + " is not available" + where +
                     "; use isph, or one process");
  if (resume) throw InputError("talus run --resume: resuming is not available" + where);
}

json distribution_json(const State& s) {
  const auto& ps = s.particles;
  const auto& dec = s.decomposition;
  const double rebuilds = static_cast<double>(std::max<std::size_t>(dec.rebuilds, 1));
  std::vector<double> mine{double(ps.owned()), double(ps.ghosts), dec.ghost_ratio_sum / rebuilds,
                           dec.refresh_bytes, double(dec.refreshes), dec.refresh_seconds, dec.gather_seconds,
                           dec.redistribute_seconds};
  const auto counters = s.distribution->counters();
  for (const auto& [k, v] : counters) mine.push_back(v);
  std::vector<std::size_t> counts;
  const std::vector<double> all = s.distribution->all_gather(mine, mine.size(), counts);
  json ranks = json::array();
  for (std::size_t r = 0; r < counts.size(); ++r) {
    const double* v = &all[r * mine.size()];
    json e = {{"owned", v[0]}, {"ghosts", v[1]}, {"mean_ghosts_per_owned", v[2]},
              {"ghost_refresh_bytes_received", v[3]}, {"ghost_refreshes", v[4]},
              {"wall_time", {{"ghost_refresh", v[5]}, {"gathered_view", v[6]}, {"redistribute", v[7]}}}};
    std::size_t k = 8;
    for (const auto& [name, value] : counters) e[name] = v[k++];
    ranks.push_back(e);
  }
  return {{"module", s.distribution->name()}, {"processes", s.distribution->size()},
          {"imbalance", dec.imbalance}, {"imbalance_threshold", dec.imbalance_threshold},
          {"repartitions", dec.repartitions}, {"migrated_particles", dec.migrated},
          {"rebuilds", dec.rebuilds}, {"ranks", ranks}};
}

void write_frame(VtkSeries& vtk, const State& s) {
  if (!halo::distributed(s)) {
    vtk.write(s);
    return;
  }
  State piece;
  piece.particles = s.particles;
  std::vector<std::uint8_t> keep(s.particles.size(), 1);
  std::fill(keep.begin() + static_cast<std::ptrdiff_t>(s.particles.owned()), keep.end(), 0);
  piece.particles.compact(keep);
  piece.time = s.time, piece.step = s.step;
  vtk.write(piece, s.distribution->rank(), s.distribution->size());
}

}  // namespace talus::detail
