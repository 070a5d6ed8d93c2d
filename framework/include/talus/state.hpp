#pragma once
/// The simulation state every module sees: particles, pairs, discretisation constants and time.
#include "talus/distribution.hpp"
#include "talus/neighbours.hpp"
#include "talus/particles.hpp"

#include <memory>
#include <span>
#include <vector>

namespace talus {

/// How the particles of a distributed run are spread (framework/src/distribution.cpp keeps it); empty on one process.
struct Decomposition {
  std::vector<Box> regions;              ///< each process's region, from the last partition (empty: not yet)
  std::vector<Index> ghost_source;       ///< the owned particles sent as ghosts, in plan order
  bool planned = false;                  ///< the ghost plan matches the particles
  Real imbalance_threshold = 1.1;        ///< repartition when the largest load exceeds this many times the mean
  Real imbalance = 1.0;                  ///< largest load / mean load at the last rebuild (load: neighbour count)
  std::size_t repartitions = 0, migrated = 0, rebuilds = 0;
  std::size_t refreshes = 0;             ///< ghost refreshes
  double refresh_bytes = 0.0;            ///< bytes received by this process in ghost refreshes, in total
  double ghost_ratio_sum = 0.0;          ///< sum over rebuilds of ghosts / owned (for the mean)
  double refresh_seconds = 0.0, gather_seconds = 0.0, redistribute_seconds = 0.0;  ///< wall time in each
  std::size_t gathered_step = static_cast<std::size_t>(-1);  ///< the step `gathered` was made at
  std::shared_ptr<struct State> gathered;  ///< every process's owned particles (the scenes' view), on every process
  std::vector<double> send_buffer, receive_buffer;  ///< ghost refresh scratch (kept: no allocation per refresh)
};

struct State {
  ParticleSet particles;
  /// The run's processes: nullptr or a SerialDistribution on one process (framework/src/distribution.cpp).
  Distribution* distribution = nullptr;
  Decomposition decomposition;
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
  /// The pressure each particle's friction is computed with, filled by the scheme right before Rheology::stress:
  /// the solved pressure, except on free-surface particles (stress.surface_pressure = half_layer: at least the
  /// overburden of half a particle layer) and on boundary particles whose module provides fields::shear_pressure.
  /// Rheologies read it through rheology_pressure().
  std::vector<Real> friction_pressure;
  /// friction_pressure where the scheme filled it for the current particles, else particles.p (e.g. a rheology
  /// called directly by a test).
  std::span<const Real> rheology_pressure() const {
    return friction_pressure.size() == particles.size() ? std::span<const Real>(friction_pressure)
                                                        : std::span<const Real>(particles.p);
  }
};

}  // namespace talus
