#pragma once
/// ISPH stage: the adaptive time step from the CFL, viscous (explicit stress), acceleration and rheology limits, the
/// restart limit (dt_initial, after a gate removal or release) and the growth limit (dt_growth), cut to the end time;
/// records which limit binds.
#include <map>
#include <string>
#include <vector>

#include "talus/params.hpp"
#include "talus/rheology.hpp"
#include "talus/state.hpp"

namespace talus::isph {

class TimeStep {
 public:
  /// Block `time` (and whether the stress is explicit, block `stress`).
  struct Options {
    Real cfl = 0.3, viscous_number = 0.125, force_number = 0.25, dt_max = 1e-3, dt_min = 1e-9;
    Real dt_initial = 1e-5, dt_growth = 1.25;
    bool viscous_limit = true;  ///< stress.integration = explicit: dt <= viscous_number rho h^2 / eta_max
    static Options parse(const Params& time, const Params& stress);
  };
  explicit TimeStep(const Options& o) : opt_(o) {}
  /// The step from the material's velocities and viscosities at t^n and the last step's acceleration; remembers v^n.
  /// RunError below dt_min.
  Real select(const State& s, const Rheology& rheology, Real end_time);
  /// After the step: the material's largest acceleration |v^(n+1) - v^n| / dt, for the next step's limit.
  void observe(const State& s);
  /// Particles were added or removed: the next step is dt_initial again (a new free surface, e.g. a toe).
  void restart() { last_dt = 0; }

  Real dt_cfl = 0, dt_viscous = 0, dt_force = 0, dt_rheology = 0;  ///< the last step's limits [s]
  Real acceleration = 0;  ///< the material's largest acceleration over the last step [m/s^2]
  Real last_dt = -1;      ///< the last step [s]; -1 before the first, 0 after restart()
  std::string limit;                                              ///< the one that bound
  std::map<std::string, std::size_t> counts;                      ///< how often each bound

 private:
  Options opt_;
  std::vector<Vec> v_start_;  ///< v^n, kept by select() for observe()
};

}  // namespace talus::isph
