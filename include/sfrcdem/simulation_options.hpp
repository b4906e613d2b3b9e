#pragma once
// What a Simulation is told (SimulationOptions) and what its time-step estimate returns
// (TimeStepEstimate): plain settings, apart from the driver so it stays one concept per header.
#include <cstddef>
#include <cstdint>
#include <limits>

#include "sfrcdem/contact/bond_geometry.hpp"
#include "sfrcdem/core/parallel.hpp"
#include "sfrcdem/observe/stability_guard.hpp"

namespace sfrcdem {

struct SimulationOptions {
  double skin = 0.0;                   ///< Verlet skin [m]; 0 picks 0.1·(mean radius) at the first build
  double time_step_safety = 0.8;       ///< f in dt ≤ f·dt_crit (docs/model.md §4.5) [-]
  bool check_time_step = true;         ///< re-check dt against the estimate at every rebuild
  bool progress = false;               ///< progress lines on stderr in run()
  /// How install_bond(s) treat the overlap a contact already has (contact::BondInstall): PFC's
  /// bond_only keeps the packing's forces in the linear parts, stress_free starts every bonded
  /// contact at zero force (specimen::make_simulation's choice; docs/contact_laws.md).
  contact::BondInstall bond_install = contact::BondInstall::bond_only;
  /// Seed of the per-bond random draws (a law's strength scatter): bond (a, b) gets the key
  /// contact::bond_key(bond_seed, a, b). make_simulation derives it from the specimen's seed.
  std::uint64_t bond_seed = 0;
  /// Stability guards checked at every neighbour rebuild and by check_stability
  /// (observe/stability_guard.hpp): overlap, kinetic energy, domain.
  observe::StabilityLimits guards;
  /// Threads of the force, detection and integration loops (core/parallel.hpp); any count
  /// gives the same bits. Starts at core::default_thread_count() (a program's --threads).
  int threads = core::default_thread_count();
  /// Sum the wall time of each phase of a step (Simulation::phase_times, observe/phase_times.hpp).
  bool time_phases = false;
};

/// Result of the critical time-step estimate.
struct TimeStepEstimate {
  double critical = std::numeric_limits<double>::infinity();  ///< dt_crit [s], before the safety factor
  std::size_t particle = 0;                                    ///< the limiting particle
  bool rotational = false;                                     ///< limited by a rotational DOF
};

}  // namespace sfrcdem
