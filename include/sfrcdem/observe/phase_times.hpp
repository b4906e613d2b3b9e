#pragma once
// Where a run's wall time goes: seconds per phase of Simulation::step, summed over the steps
// since the last reset, when SimulationOptions::time_phases is on (off by default: a lap is one
// clock read, ~20 ns, so the split costs a few per mille of a bonded step and more of a cheap
// one). The phases follow the step (simulation.hpp):
//   integrate   integrator.pre_force, the force clear and integrator.post_force
//   neighbors   the staleness check and, when due, the rebuild (pair search, contacts' slots)
//   detect      new contacts on the listed pairs
//   forces      each law's force kernel (geometry, law, energy tally), per law
//   scatter     adding the contact loads to the particles, crack logging, contact removal and
//               the occasional re-sort of a list into particle order; on one thread the adding
//               is fused into each contact's evaluation and counted in forces
//   boundaries  walls, gravity, bar interfaces, in declaration order
//   observers   the observer of Simulation::run
#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace sfrcdem::observe {

struct PhaseTimes {
  enum Phase : std::uint8_t { integrate, neighbors, detect, forces, scatter, boundaries, observers, count };
  static constexpr std::array<std::string_view, count> names = {"integrate", "neighbors", "detect", "forces",
                                                                "scatter",   "boundaries", "observers"};
  std::array<double, count> seconds{};  ///< per phase [s]
  std::vector<std::string> law_names;   ///< in law order
  std::vector<double> law_seconds;      ///< the forces phase per law, in law order [s]
  std::uint64_t steps = 0;              ///< steps timed

  double total() const {
    double t = 0.0;
    for (double s : seconds) t += s;
    return t;
  }
};

/// Laps of a steady clock charged to phases; does nothing while not running.
class PhaseClock {
 public:
  using Clock = std::chrono::steady_clock;

  /// Starts a step's laps (when `on`): the time to the first lap goes to that lap's phase.
  void begin(bool on) {
    running_ = on;
    if (on) last_ = Clock::now();
  }
  /// Charges the time since the previous lap to `phase` (and to law `law` of the forces phase).
  void lap(PhaseTimes& times, PhaseTimes::Phase phase, std::size_t law = kNoLaw) {
    if (!running_) return;
    const Clock::time_point now = Clock::now();
    const double s = std::chrono::duration<double>(now - last_).count();
    times.seconds[phase] += s;
    if (law != kNoLaw && law < times.law_seconds.size()) times.law_seconds[law] += s;
    last_ = now;
  }
  void stop() { running_ = false; }
  bool running() const { return running_; }

  static constexpr std::size_t kNoLaw = static_cast<std::size_t>(-1);

 private:
  bool running_ = false;
  Clock::time_point last_{};
};

}  // namespace sfrcdem::observe
