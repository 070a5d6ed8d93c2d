#pragma once
/// The simulation state every module sees: particles, pairs, discretisation constants and time.
#include "talus/neighbours.hpp"
#include "talus/particles.hpp"

namespace talus {

struct State {
  ParticleSet particles;
  PairList pairs;
  Domain domain;
  Real dx = 0.0;    ///< initial particle spacing [m]
  Real h = 0.0;     ///< smoothing length [m]
  Real rho0 = 0.0;  ///< rest density of the material [kg/m^3]
  Vec gravity = Vec::Zero();  ///< body force per unit mass [m/s^2], in the computational frame
  Real time = 0.0;  ///< simulated time [s]
  Real dt = 0.0;    ///< current time step [s]
  std::size_t step = 0;
  /// Velocity gradient (grad v)_ij = d v_i / d x_j of every particle at x^n, v^n (eq. 23 before symmetrisation,
  /// corrected gradients, the walls' shear velocity), filled each step before the rheology is called when
  /// velocity_gradient_wanted is set (a module sets it in setup(), e.g. a law that needs the spin for an objective
  /// stress rate) or the framework needs it itself (stress.remainder = transpose). Recomputed after every re-sort:
  /// not a particle field, not carried between steps.
  bool velocity_gradient_wanted = false;
  std::vector<Mat> velocity_gradient;
};

}  // namespace talus
