#pragma once
// The split Hopkinson pressure bar around a DEM specimen (docs/architecture.md §1, docs/targets.md §3,
// docs/study.md §6; docs/shpb.md §8): incident bar with its source (prescribed pulse, flat or
// shaped elastic striker, rigid striker), transmitted bar with a quiet (or free) far end, and
// two shpb::BarInterface platens, boundaries of the specimen Simulation, that carry the
// contact force to the bar ends and ride on them.
//
// Time stepping: ONE common step Δt for bars and particles, bars first (bar_interface.hpp):
// one leapfrog for the whole system, platen forces sampled every bar step (ForceMode::sampled),
// so the platen work and the bar-end work agree to round-off (docs/shpb.md §6 measured the
// sub-cycled alternative at 0.8 % energy error). Δt is the DEM's (time_step, or
// time_step_safety × the specimen's critical step). The bar cells are then sized from Δt:
// the platen contacts are an extra stiffness k_p on the end node, and Gershgorin's bound
// Δt ≤ √(2 m_end/(k_cell + k_p)) with m_end = ρAΔx/2, k_cell = EA/Δx gives
//     ρA Δx² − Δt² k_p Δx − Δt² EA ≥ 0,  Δx ≥ (Δt² k_p + √(Δt⁴k_p² + 4ρA·EA Δt²)) / (2ρA),
// i.e. Courant c0Δt/Δx slightly below 1 (0.988–0.998 in the tests and examples). k_p is
// platen_stiffness_margin × the sum of the fresh contact stiffnesses of the balls within one
// radius of each face; every DEM step checks the real k_p against the bound and throws if it
// is exceeded (a C = 1 bar with any extra end stiffness has an end-localised unstable mode).
// A rigid striker's contact spring enters the incident bar's sizing the same way.
//
// Phases of run():
//   1. bars alone (cheap) until the incident front reaches the node two cells before the
//      specimen face (the FD domain of dependence moves one node per step, so the end node is
//      still exactly at rest one step later, when the DEM is primed);
//   2. bars + DEM for specimen_duration (default min(1.25 T, the window before the
//      impact-end reflection returns to the incident gauge), T the pulse duration) plus the
//      numerical precursor lead;
//   3. platens detached (bar ends free), bars alone until the last specimen-face signal of
//      that window has reached both gauges. What the gauges record after it left the faces
//      is never used by the analysis window.
// Records: bar gauges every bar step; per DEM step the platen forces F1 (incident side) and
// F2 (transmitted side, both compressive positive), platen velocities and displacements along
// the bar axis, crack and bond counts. Analysis: analyze_waves (three-/two-wave from the
// gauges) and analyze_platens (forces and velocities measured on the platens), the plateau
// strain rate of the three-wave analysis, DIF = σ_peak/f_cs and the CEB-FIP 1990, fib MC2010
// and Tedesco–Ross 1998 DIFs at that rate (shpb/dif.hpp). Energy: energy() closes bars + DEM
// ledger + quiet-end absorption against the pulse energy.
#include <algorithm>
#include <chrono>
#include <concepts>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <numbers>
#include <sstream>
#include <string>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "sfrcdem/shpb/bar_interface.hpp"
#include "sfrcdem/core/error.hpp"
#include "sfrcdem/core/stop_request.hpp"
#include "sfrcdem/core/vec.hpp"
#include "sfrcdem/detail/fields.hpp"
#include "sfrcdem/io/atomic_file.hpp"
#include "sfrcdem/io/binary.hpp"
#include "sfrcdem/io/sealed_file.hpp"
#include "sfrcdem/observe/specimen_history.hpp"
#include "sfrcdem/shpb/bar.hpp"
#include "sfrcdem/shpb/bar_system.hpp"
#include "sfrcdem/shpb/dif.hpp"
#include "sfrcdem/shpb/layout.hpp"
#include "sfrcdem/shpb/pulse.hpp"
#include "sfrcdem/shpb/shpb_params.hpp"
#include "sfrcdem/shpb/shpb_result.hpp"
#include "sfrcdem/shpb/striker.hpp"
#include "sfrcdem/shpb/wave_analysis.hpp"

namespace sfrcdem::shpb {

namespace shpb_detail {
template <class T>
struct is_bar_interface : std::false_type {};
template <class L>
struct is_bar_interface<shpb::BarInterface<L>> : std::true_type {};

/// Smallest cell Δx [m] for which Δt is within Gershgorin's bound with stiffness k on an end
/// node (header comment).
inline double cell_for_step(const BarParams& p, double dt, double k_end) {
  const double rho_a = p.density * p.area(), ea = p.youngs_modulus * p.area();
  const double b = dt * dt * k_end;
  return (b + std::sqrt(b * b + 4.0 * rho_a * ea * dt * dt)) / (2.0 * rho_a);
}
/// The bar with whole cells no smaller than `cell` (length kept exactly).
inline BarParams sized(BarParams p, double cell, const std::string& name) {
  const double n = std::floor(p.length / cell * (1.0 + 1e-12));
  require(n >= 4, name + ".length", "at least 4 cells of c0·time_step (" + sfrcdem::detail::format_value(cell) + " m)",
          p.length);
  p.cell_size = p.length / n;
  return p;
}
inline double pulse_duration(const StrainPulse& p) {
  return std::visit(
      [](const auto& q) -> double {
        using Q = std::remove_cvref_t<decltype(q)>;
        if constexpr (std::is_same_v<Q, TablePulse>) return q.times.back() - q.times.front();
        else return q.end_time() - q.start_time;
      },
      p);
}
inline double pulse_start(const StrainPulse& p) {
  return std::visit(
      [](const auto& q) -> double {
        using Q = std::remove_cvref_t<decltype(q)>;
        if constexpr (std::is_same_v<Q, TablePulse>) return q.times.front();
        else return q.start_time;
      },
      p);
}
}  // namespace shpb_detail

/// Incident bar + source + transmitted bar around the specimen `Sim`, whose boundaries
/// IncidentPlaten and TransmittedPlaten are shpb::BarInterface platens (unattached: the
/// constructor places and attaches them).
template <class Sim, std::size_t IncidentPlaten = 0, std::size_t TransmittedPlaten = 1>
class SplitHopkinsonBar {
 public:
  SplitHopkinsonBar(const SplitHopkinsonBarParams& params, Sim specimen)
      : params_(params), sim_(std::move(specimen)), bars_(std::make_unique<BarSystem>()) {
    using PI = std::remove_cvref_t<decltype(sim_.template boundary<IncidentPlaten>())>;
    using PT = std::remove_cvref_t<decltype(sim_.template boundary<TransmittedPlaten>())>;
    static_assert(shpb_detail::is_bar_interface<PI>::value && shpb_detail::is_bar_interface<PT>::value,
                  "the platen boundaries of a SplitHopkinsonBar specimen must be shpb::BarInterface");
    static_assert(IncidentPlaten != TransmittedPlaten, "the two platens must be different boundaries");
    params_.validate("shpb.");
    axis_ = params_.axis.normalized();
    place_specimen();
    initial_bonds_ = sim_.bond_count();
    choose_time_step();
    build_bars();
    attach_platens();
    check_layout();
  }

  SplitHopkinsonBar(const SplitHopkinsonBar&) = delete;
  SplitHopkinsonBar& operator=(const SplitHopkinsonBar&) = delete;
  SplitHopkinsonBar(SplitHopkinsonBar&&) = default;  // the bars live on the heap: platen pointers stay valid
  SplitHopkinsonBar& operator=(SplitHopkinsonBar&&) = default;

  // ---- set-up -----------------------------------------------------------------------------
  const SplitHopkinsonBarParams& params() const { return params_; }
  Sim& specimen() { return sim_; }
  const Sim& specimen() const { return sim_; }
  BarSystem& bars() { return *bars_; }
  const BarSystem& bars() const { return *bars_; }
  const Bar& incident_bar() const { return bars_->bar(incident_); }
  const Bar& transmitted_bar() const { return bars_->bar(transmitted_); }
  auto& incident_platen() { return sim_.template boundary<IncidentPlaten>(); }
  auto& transmitted_platen() { return sim_.template boundary<TransmittedPlaten>(); }
  const auto& incident_platen() const { return sim_.template boundary<IncidentPlaten>(); }
  const auto& transmitted_platen() const { return sim_.template boundary<TransmittedPlaten>(); }
  const Gauge& incident_gauge() const { return incident_bar().gauge(incident_gauge_); }
  const Gauge& transmitted_gauge() const { return transmitted_bar().gauge(transmitted_gauge_); }
  double time_step() const { return dt_; }                 ///< common Δt [s]
  /// c0Δt/Δx of the incident bar at the common step [-] (just below 1: header comment).
  double courant_number() const { return incident_bar().wave_speed() * dt_ / incident_bar().cell_size(); }
  double specimen_length() const { return length_; }       ///< L_s [m]
  double specimen_area() const { return params_.specimen_area; }  ///< A_s [m²]
  double pulse_duration() const { return pulse_duration_; }  ///< T [s] of the incident pulse
  double specimen_duration() const { return analysis_duration_; }  ///< analysis window at the faces [s]
  const BarLayout& layout() const { return layout_; }
  const std::vector<std::string>& warnings() const { return warnings_; }
  /// Platen stiffness [N/m] the bar end cells are sized for (incident, transmitted).
  std::pair<double, double> platen_stiffness_limits() const { return {k_limit_[0], k_limit_[1]}; }
  /// Largest k_platen/limit met so far [-] (must stay ≤ 1).
  double platen_stiffness_usage() const { return k_usage_; }

  // ---- run --------------------------------------------------------------------------------
  double dem_start_time() const { return dem_start_; }   ///< bar clock when the DEM started [s]
  double dem_end_time() const { return dem_end_; }       ///< bar clock when it stopped [s]
  std::uint64_t bar_steps() const { return bar_steps_; }
  std::uint64_t dem_steps() const { return sim_.step_count(); }
  const std::vector<SpecimenSample>& samples() const { return samples_; }
  /// The specimen every history_stride DEM steps and at the end of the coupled phase.
  const observe::SpecimenHistory& history() const { return history_; }
  /// Adds the derived columns (core contacts, fragments, fibre stress) to the history; call
  /// before run() and before load_checkpoint (observe::SpecimenProbe).
  void set_specimen_probe(observe::SpecimenProbe probe) { history_.set_probe(std::move(probe)); }

  /// Runs the three phases (header comment); observer(*this) after every DEM step. After
  /// load_checkpoint it continues from the saved step, to the same result bit for bit.
  template <class Observer>
    requires std::invocable<Observer&, const SplitHopkinsonBar&>
  SplitHopkinsonResult run(Observer&& observer, const ShpbRunOptions& opt = {}) {
    if (phase_ == Phase::done) throw SimulationError("SplitHopkinsonBar::run: already run (build a new one for another test)");
    if (!opt.checkpoint_path.empty())
      require(opt.checkpoint_interval_s > 0 && std::isfinite(opt.checkpoint_interval_s), "shpb.checkpoint_interval_s",
              "> 0 and finite", opt.checkpoint_interval_s);
    if (opt.print_warnings && bar_steps_ == 0)
      for (const std::string& w : warnings_) std::fprintf(stderr, "shpb: warning: %s\n", w.c_str());
    const auto wall_start = std::chrono::steady_clock::now();
    auto last_print = wall_start, last_checkpoint = wall_start;
    // Rate and ETA from the phase in progress (bars alone run far faster than with the DEM).
    double t_ref = bars_->time();
    auto wall_ref = wall_start;
    const double dt = dt_;
    const Bar& inc = bars_->bar(incident_);
    // A guard that fails (observe/stability_guard.hpp) or any other error during the run says
    // where the last checkpoint that passed the guards is.
    try {
      for (;;) {
        bars_->step(dt);
        ++bar_steps_;
        const double t = bars_->time();
        if (phase_ == Phase::waiting) {
          if (front_reached_face(inc)) {
            phase_ = Phase::coupled;  // the DEM joins from the next bar step (end node still at rest)
            dem_start_ = t;
            dem_end_ = t + dem_duration_;
            t_ref = t, wall_ref = std::chrono::steady_clock::now();
          } else if (t > arrival_deadline_) {
            throw SimulationError("shpb: the incident wave has not reached the specimen face by t = " +
                                  sfrcdem::detail::format_value(t) + " s (expected about " +
                                  sfrcdem::detail::format_value(expected_arrival_) + " s): check the source");
          }
        } else if (phase_ == Phase::coupled) {
          sim_.step(dt);
          check_platen_stiffness();
          if (sim_.step_count() % static_cast<std::uint64_t>(params_.record_stride) == 0) record(t);
          if (sim_.step_count() % static_cast<std::uint64_t>(params_.history_stride) == 0) record_history(t);
          observer(*this);
          if (t >= dem_end_ - 0.5 * dt) {
            if (samples_.empty() || samples_.back().time != t) record(t);
            if (history_.rows() == 0 || history_.at(history_.rows() - 1, "time_s") != t) record_history(t);
            incident_platen().detach();
            transmitted_platen().detach();
            phase_ = Phase::tail;
            bars_end_ = t + tail_;
            t_ref = t, wall_ref = std::chrono::steady_clock::now();
          }
        } else if (t >= bars_end_ - 0.5 * dt) {
          break;
        }
        const auto now = std::chrono::steady_clock::now();
        if (!opt.checkpoint_path.empty()) {
          const bool by_steps = opt.checkpoint_every_dem_steps > 0 && phase_ == Phase::coupled &&
                                sim_.step_count() % opt.checkpoint_every_dem_steps == 0;
          if (by_steps || std::chrono::duration<double>(now - last_checkpoint).count() >= opt.checkpoint_interval_s) {
            save_checkpoint(opt.checkpoint_path);
            last_checkpoint = now;
          }
        }
        if (core::stop_requested()) {
          const std::string where = "bar step " + std::to_string(bar_steps_) + " (DEM step " +
                                    std::to_string(sim_.step_count()) + ", t = " + sfrcdem::detail::format_value(t) + " s)";
          if (!opt.checkpoint_path.empty()) save_checkpoint(opt.checkpoint_path);
          core::throw_if_stop_requested("shpb", where,
                                        opt.checkpoint_path.empty()
                                            ? std::string("no checkpoint was asked for, nothing saved")
                                            : "checkpoint written to " + opt.checkpoint_path.string() +
                                                  " (continue with --resume)");
        }
        if (opt.progress && std::chrono::duration<double>(now - last_print).count() >= opt.progress_interval_s) {
          last_print = now;
          print_progress(t, t_ref, std::chrono::duration<double>(now - wall_ref).count(),
                         std::chrono::duration<double>(now - wall_start).count());
        }
      }
    } catch (const SimulationError& e) {
      throw SimulationError(std::string(e.what()) + "; " +
                            (opt.checkpoint_path.empty() || last_checkpoint_dem_step_ < 0
                                 ? std::string("no checkpoint of this run holds a good state")
                                 : "the last good state is in " + opt.checkpoint_path.string() + " (DEM step " +
                                       std::to_string(last_checkpoint_dem_step_) + ")"));
    }
    phase_ = Phase::done;
    wall_seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    return analyze();
  }
  SplitHopkinsonResult run(const ShpbRunOptions& opt = {}) {
    return run([](const SplitHopkinsonBar&) {}, opt);
  }
  double wall_seconds() const { return wall_seconds_; }  ///< wall time of run() [s]

  // ---- checkpoint -------------------------------------------------------------------------
  /// Writes the running state (bars, gauges, platens, the specimen Simulation, samples, phase)
  /// atomically to `path`. A SplitHopkinsonBar built again with the same parameters and the
  /// same specimen reads it with load_checkpoint and run() continues bit for bit.
  void save_checkpoint(const std::filesystem::path& path) {
    if (phase_ != Phase::waiting) sim_.check_stability(dt_);  // a checkpoint holds a good state or none
    std::ostringstream buffer(std::ios::binary);
    io::BinaryWriter w(buffer);
    w.string(checkpoint_signature());
    w.value(dt_), w.value(phase_), w.value(bar_steps_), w.value(dem_start_), w.value(dem_end_), w.value(bars_end_);
    w.value(k_usage_), w.vector(samples_);
    history_.save(w);
    bars_->save_state(w);
    incident_platen().allow_checkpoint(true), transmitted_platen().allow_checkpoint(true);
    try {
      sim_.save(w);
    } catch (...) {
      incident_platen().allow_checkpoint(false), transmitted_platen().allow_checkpoint(false);
      throw;
    }
    incident_platen().allow_checkpoint(false), transmitted_platen().allow_checkpoint(false);
    if (!w.ok()) throw SimulationError("shpb: cannot serialise checkpoint " + path.string());
    io::write_file_atomically(path, io::seal(io::kShpbCheckpoint, buffer.str()));
    last_checkpoint_dem_step_ = static_cast<std::int64_t>(sim_.step_count());
  }
  /// Reads a checkpoint written by save_checkpoint of a test set up the same way (same
  /// parameters and specimen: the time step and the bars' cells must match).
  void load_checkpoint(const std::filesystem::path& path) {
    if (bar_steps_ != 0) throw SimulationError("shpb: load_checkpoint on a test that has already run");
    // Sealed (io/sealed_file.hpp): a corrupted, truncated or foreign file is refused here,
    // before any of the test's state is touched.
    std::istringstream in(io::read_sealed_file(io::kShpbCheckpoint, path), std::ios::binary);
    io::BinaryReader r(in, path.string());
    r.expect(checkpoint_signature());
    double dt = 0.0;
    r.value(dt);
    if (dt != dt_)
      r.fail("it was written by a test with another time step (" + sfrcdem::detail::format_value(dt) + " s, here " +
             sfrcdem::detail::format_value(dt_) + " s): the set-up or the specimen differs");
    r.value(phase_), r.value(bar_steps_), r.value(dem_start_), r.value(dem_end_), r.value(bars_end_);
    r.value(k_usage_), r.vector(samples_);
    history_.load(r);
    bars_->load_state(r);
    incident_platen().allow_checkpoint(true), transmitted_platen().allow_checkpoint(true);
    try {
      sim_.load(r);
    } catch (...) {
      incident_platen().allow_checkpoint(false), transmitted_platen().allow_checkpoint(false);
      throw;
    }
    incident_platen().allow_checkpoint(false), transmitted_platen().allow_checkpoint(false);
    if (phase_ == Phase::done) throw InputError("checkpoint " + path.string() + " is of a finished test");
    last_checkpoint_dem_step_ = static_cast<std::int64_t>(sim_.step_count());
  }

  // ---- analysis and energy ----------------------------------------------------------------
  /// Platen forces and velocities as the wave analysis takes them.
  PlatenRecord platen_record() const {
    PlatenRecord r;
    for (const SpecimenSample& s : samples_) {
      r.time.push_back(s.time);
      r.force_incident.push_back(s.force_incident);
      r.force_transmitted.push_back(s.force_transmitted);
      r.velocity_incident.push_back(s.velocity_incident);
      r.velocity_transmitted.push_back(s.velocity_transmitted);
    }
    return r;
  }

  SplitHopkinsonResult analyze() const {
    if (samples_.size() < 2) throw SimulationError("shpb: nothing to analyse (run() first)");
    SplitHopkinsonResult r;
    r.warnings = warnings_;
    WaveAnalysisSetup s = wave_setup_from_bars(incident_bar(), incident_gauge(), transmitted_bar(), transmitted_gauge(),
                                               params_.specimen_area, length_);
    s.static_strength = params_.static_strength;
    s.duration = analysis_duration_;
    r.waves = analyze_waves(incident_gauge().history(), transmitted_gauge().history(), s);
    for (const std::string& w : r.waves.warnings) r.warnings.push_back(w);
    const SummaryOptions opt{params_.static_strength, s.equilibrium_limit, s.equilibrium_from_fraction};
    r.platens = analyze_platens(platen_record(), params_.specimen_area, length_, opt);
    r.static_strength = params_.static_strength;
    r.strain_rate = r.waves.three_wave.plateau_strain_rate;
    r.dif = r.waves.three_wave.dif;
    if (params_.static_strength > 0 && r.strain_rate > 0) {
      r.dif_ceb_fip_1990 = dif::ceb_fip_1990(r.strain_rate, params_.static_strength);
      r.dif_fib_mc2010 = dif::fib_mc2010(r.strain_rate);
      r.dif_tedesco_ross_1998 = dif::tedesco_ross_1998(r.strain_rate);
    }
    return r;
  }

  ShpbEnergy energy() const {
    ShpbEnergy e;
    const Bar& inc = incident_bar();
    const Bar& tra = transmitted_bar();
    e.input = bars_initial_energy_ + (params_.source.kind == SourceKind::pulse ? inc.end_work(End::left) : 0.0);
    e.bars = bars_->energy();
    e.quiet_end = tra.dashpot_dissipation(End::right);
    e.interface_loss = bars_->interface_loss();
    e.bar_platen_work = inc.end_work(End::right) + tra.end_work(End::left);
    e.pending = incident_platen().pending_bar_work() + transmitted_platen().pending_bar_work();
    const auto d = sim_.energy();
    e.specimen = d.kinetic + d.strain + d.dissipated();
    e.specimen_initial = d.initial;
    e.specimen_residual = d.residual();
    e.platen_work = incident_platen().work() + transmitted_platen().work();
    return e;
  }

 private:
  enum class Phase : std::uint8_t { waiting, coupled, tail, done };

  static std::string checkpoint_signature() {
    return "sfrcdem-shpb-checkpoint-2:" + std::to_string(sizeof(SpecimenSample));
  }

  // Step, simulated time, rate and ETA on stderr: the remaining simulated time over the
  // simulated-time rate of the phase in progress (an ETA from the bars-only phase is low).
  void print_progress(double t, double t_ref, double wall_since_ref, double wall) const {
    const SpecimenSample* s = samples_.empty() ? nullptr : &samples_.back();
    const double end = phase_ == Phase::tail ? bars_end_ : (std::isfinite(dem_end_) ? dem_end_ + tail_ : expected_arrival_ + dem_duration_ + tail_);
    const double rate = wall_since_ref > 0 ? (t - t_ref) / wall_since_ref : 0.0;  // simulated s per wall s
    const double eta = rate > 0 ? std::max(0.0, end - t) / rate : 0.0;
    std::fprintf(stderr,
                 "shpb: t = %.2f us (%s), DEM step %llu, %.3g DEM steps/s, F1 = %.4g N, F2 = %.4g N, cracks %zu, "
                 "wall %.1f s, ETA %.0f s\n",
                 t * 1e6, phase_ == Phase::waiting ? "bars only" : phase_ == Phase::coupled ? "bars + specimen" : "bars, tail",
                 static_cast<unsigned long long>(sim_.step_count()), phase_ == Phase::coupled && dt_ > 0 ? rate / dt_ : 0.0,
                 s ? s->force_incident : 0.0, s ? s->force_transmitted : 0.0, s ? s->cracks : std::size_t{0}, wall, eta);
  }

  // Specimen extent along the axis → platen faces, L_s, the lateral centre and radius.
  void place_specimen() {
    const auto& p = sim_.particles();
    require(p.size() > 0, "shpb.specimen", "at least one particle", 0.0);
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    Vec3 centre = Vec3::Zero();
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double s = p.position(i).dot(axis_);
      lo = std::min(lo, s - p.radius[i]);
      hi = std::max(hi, s + p.radius[i]);
      centre += p.position(i) - s * axis_;
    }
    centre /= static_cast<double>(p.size());
    double lateral = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const Vec3 x = p.position(i);
      lateral = std::max(lateral, (x - x.dot(axis_) * axis_ - centre).norm() + p.radius[i]);
    }
    face_lo_ = centre + lo * axis_;
    face_hi_ = centre + hi * axis_;
    gap_ = hi - lo;
    length_ = params_.specimen_length > 0 ? params_.specimen_length : gap_;
    lateral_radius_ = lateral;
  }

  void choose_time_step() {
    const auto est = sim_.critical_time_step();
    if (params_.time_step > 0) {
      dt_ = params_.time_step;
      sim_.check_time_step(dt_);
    } else {
      if (!std::isfinite(est.critical))
        throw InputError("shpb.time_step: the specimen has no contacts to estimate a critical step from; give time_step");
      dt_ = params_.time_step_safety * est.critical;
    }
  }

  // Σ fresh platen-contact stiffness of the balls within one radius of a face.
  template <class Platen>
  double face_stiffness(const Platen& platen, bool low_face) const {
    const auto& p = sim_.particles();
    double k = 0.0;
    const double lo = face_lo_.dot(axis_), hi = face_hi_.dot(axis_);
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double s = p.position(i).dot(axis_);
      const double gap = low_face ? s - p.radius[i] - lo : hi - s - p.radius[i];
      if (gap < p.radius[i]) k += platen.fresh_contact_stiffness(p, i);
    }
    return k;
  }

  void build_bars() {
    const double dt = dt_;
    const double margin = params_.platen_stiffness_margin;
    const double k_inc = margin * face_stiffness(incident_platen(), true);
    const double k_tra = margin * face_stiffness(transmitted_platen(), false);
    double k_inc_left = 0.0;
    if (params_.source.kind == SourceKind::rigid_striker) {
      const RigidStrikerParams& rs = params_.source.rigid_striker;
      k_inc_left = rs.contact_stiffness;
      require(dt <= std::sqrt(2.0 * rs.mass / rs.contact_stiffness), "shpb.source.rigid_striker.contact_stiffness",
              "<= 2 M/time_step^2 = " + sfrcdem::detail::format_value(2.0 * rs.mass / (dt * dt)) + " N/m",
              rs.contact_stiffness);
    }
    const BarParams inc = shpb_detail::sized(
        params_.incident_bar, shpb_detail::cell_for_step(params_.incident_bar, dt, std::max(k_inc, k_inc_left)),
        "shpb.incident_bar");
    const BarParams tra = shpb_detail::sized(params_.transmitted_bar,
                                             shpb_detail::cell_for_step(params_.transmitted_bar, dt, k_tra),
                                             "shpb.transmitted_bar");
    BarSystem& line = *bars_;
    switch (params_.source.kind) {
      case SourceKind::elastic_striker: {
        const ElasticStrikerParams& s = params_.source.striker;
        BarParams sp = s.bar;
        sp.cell_size = sp.length;
        sp.cell_size = shpb_detail::sized(sp, sp.wave_speed() * dt, "shpb.source.striker").cell_size;
        line.add_bar(make_striker(sp, s.impact_velocity, "striker", s.area));
        incident_ = line.add_bar(Bar(inc, "incident"), {InterfaceKind::contact, 0.0, s.gap});
        break;
      }
      case SourceKind::rigid_striker:
        incident_ = line.add_bar(Bar(inc, "incident"));
        line.set_rigid_striker(params_.source.rigid_striker);
        break;
      case SourceKind::pulse:
        incident_ = line.add_bar(Bar(inc, "incident"));
        apply_pulse(line.bar(incident_), End::left, params_.source.pulse);
        break;
    }
    transmitted_ = line.add_bar(Bar(tra, "transmitted"), {InterfaceKind::open, 0.0, gap_});
    if (params_.quiet_transmitted_end) line.bar(transmitted_).set_quiet(End::right);
    line.set_time_step(dt);  // throws naming the bar or interface if Δt is above the stable step
    const double a = params_.incident_gauge_position >= 0 ? params_.incident_gauge_position : 0.5 * inc.length;
    const double xt = params_.transmitted_gauge_position >= 0 ? params_.transmitted_gauge_position : 0.5 * tra.length;
    incident_gauge_ = line.bar(incident_).add_gauge(a, "incident");
    transmitted_gauge_ = line.bar(transmitted_).add_gauge(xt, "transmitted");
    bars_initial_energy_ = line.energy();
    // Stiffness the end nodes take before Δt leaves Gershgorin's bound: 2m/Δt² − k_cell.
    const Bar& bi = line.bar(incident_);
    const Bar& bt = line.bar(transmitted_);
    k_limit_[0] = 2.0 * bi.node_mass(bi.node_count() - 1) / (dt * dt) - bi.cell_stiffness(bi.cell_count() - 1);
    k_limit_[1] = 2.0 * bt.node_mass(0) / (dt * dt) - bt.cell_stiffness(0);
  }
  void attach_platens() {
    BarSystem& line = *bars_;
    incident_platen().attach(line.bar(incident_), End::right, face_lo_, axis_, ForceMode::sampled);
    transmitted_platen().attach(line.bar(transmitted_), End::left, face_hi_, axis_, ForceMode::sampled);
    // The platens' candidate particles were listed where the planes stood when the specimen's
    // neighbour list was last built (before they were placed here); list them again now, or a
    // face would find its particles only at the next rebuild, after the specimen has moved
    // about half a skin (seen: the transmitted face touched 56 µs late, 20 µm away).
    incident_platen().on_neighbor_rebuild(sim_.particles(), sim_.options().skin);
    transmitted_platen().on_neighbor_rebuild(sim_.particles(), sim_.options().skin);
  }

  void check_layout() {
    const Bar& inc = incident_bar();
    const Bar& tra = transmitted_bar();
    layout_.incident_length = inc.length();
    layout_.incident_gauge_position = incident_gauge().position();
    layout_.incident_wave_speed = inc.wave_speed();
    layout_.transmitted_length = tra.length();
    layout_.transmitted_gauge_position = transmitted_gauge().position();
    layout_.transmitted_wave_speed = tra.wave_speed();
    layout_.transmitted_far_end_quiet = params_.quiet_transmitted_end;
    const double ci = inc.wave_speed(), ct = tra.wave_speed();
    switch (params_.source.kind) {
      case SourceKind::pulse:
        pulse_duration_ = shpb_detail::pulse_duration(params_.source.pulse);
        expected_arrival_ = shpb_detail::pulse_start(params_.source.pulse) + inc.length() / ci;
        break;
      case SourceKind::elastic_striker: {
        const ElasticStrikerParams& s = params_.source.striker;
        pulse_duration_ = 2.0 * s.bar.length / s.bar.wave_speed();
        expected_arrival_ = (s.impact_velocity > 0 ? s.gap / s.impact_velocity : 0.0) + inc.length() / ci;
        break;
      }
      case SourceKind::rigid_striker: {
        const RigidStrikerParams& s = params_.source.rigid_striker;
        const RigidStrikerResponse resp(s.mass, s.impact_velocity, s.contact_stiffness, inc.impedance(End::left));
        // Overdamped contact: the pulse decays as exp(−tZ/M); five decay times hold 99 % of it.
        pulse_duration_ = std::isfinite(resp.contact_duration()) ? resp.contact_duration()
                                                                 : 5.0 * s.mass / inc.impedance(End::left);
        expected_arrival_ = (s.impact_velocity > 0 ? s.gap / s.impact_velocity : 0.0) + inc.length() / ci;
        break;
      }
    }
    if (params_.source.kind != SourceKind::pulse && !(expected_arrival_ > 0 && std::isfinite(expected_arrival_)))
      throw InputError("shpb.source: the striker must move towards the incident bar (impact_velocity > 0)");
    warnings_ = pulse_overlap_warnings(layout_, pulse_duration_);
    // Longest face window no reflection disturbs (wave_analysis.hpp's window, from the layout).
    double clean = 2.0 * layout_.incident_gauge_position / ci;
    if (!params_.quiet_transmitted_end)
      clean = std::min(clean, 2.0 * (tra.length() - layout_.transmitted_gauge_position) / ct);
    analysis_duration_ = params_.specimen_duration > 0 ? params_.specimen_duration : std::min(1.25 * pulse_duration_, clean);
    // At C < 1 the FD front runs ahead of c0 by a precursor (≤ (1/C − 1) of the travel time):
    // the DEM starts that much before the physical front, and runs that much longer.
    const double courant = std::min(courant_number(), 1.0);
    const double lead = (1.0 / courant - 1.0) * inc.length() / ci + 10.0 * dt_;
    dem_duration_ = analysis_duration_ + lead;
    tail_ = std::max((inc.length() - layout_.incident_gauge_position) / ci, layout_.transmitted_gauge_position / ct) +
            lead + 10.0 * dt_;
    arrival_deadline_ = 2.0 * expected_arrival_ + 100.0 * dt_;
    // 5 % slack: balls packed against a vessel of the bar's diameter overlap its wall a little.
    if (lateral_radius_ > 0.525 * params_.incident_bar.diameter ||
        lateral_radius_ > 0.525 * params_.transmitted_bar.diameter)
      warnings_.push_back("the specimen (radius " + sfrcdem::detail::format_value(lateral_radius_) +
                          " m) is wider than a bar: the platens are infinite planes, so the bar face is taken as "
                          "covering the whole specimen");
    const double as_dem = std::numbers::pi * lateral_radius_ * lateral_radius_;
    if (params_.specimen_area > 1.5 * as_dem || params_.specimen_area < 0.5 * as_dem)
      warnings_.push_back("specimen_area " + sfrcdem::detail::format_value(params_.specimen_area) +
                          " m2 differs from the particles' circumscribed section " +
                          sfrcdem::detail::format_value(as_dem) + " m2 by more than 50 %");
  }

  // The incident front has reached the node two cells before the specimen face.
  static bool front_reached_face(const Bar& b) {
    const int i = b.node_count() - 3;
    return b.displacement()[i] != 0.0 || b.velocity()[i] != 0.0;
  }

  void check_platen_stiffness() {
    const double k[2] = {incident_platen().contact_stiffness(), transmitted_platen().contact_stiffness()};
    for (int s = 0; s < 2; ++s) {
      const double usage = k_limit_[s] > 0 ? k[s] / k_limit_[s] : std::numeric_limits<double>::infinity();
      k_usage_ = std::max(k_usage_, usage);
      if (usage > 1.0)
        throw SimulationError(std::string("shpb: the ") + (s == 0 ? "incident" : "transmitted") +
                              " platen's contact stiffness " + sfrcdem::detail::format_value(k[s]) +
                              " N/m exceeds the " + sfrcdem::detail::format_value(k_limit_[s]) +
                              " N/m its bar end cell was sized for (the bar would go unstable): raise "
                              "platen_stiffness_margin");
    }
  }

  void record(double t) {
    const auto& pi = incident_platen();
    const auto& pt = transmitted_platen();
    SpecimenSample s;
    s.time = t;
    s.force_incident = pi.compressive_force();
    s.force_transmitted = pt.compressive_force();
    s.velocity_incident = pi.axial_velocity();
    s.velocity_transmitted = pt.axial_velocity();
    s.displacement_incident = pi.axial_displacement();
    s.displacement_transmitted = pt.axial_displacement();
    s.cracks = sim_.cracks().size();
    // Every crack is one bond lost (bonds are not installed during a test): no O(contacts) count.
    s.bonds = initial_bonds_ >= s.cracks ? initial_bonds_ - s.cracks : 0;
    s.contacts = sim_.contact_count();
    samples_.push_back(s);
  }

  void record_history(double t) {
    const auto& pi = incident_platen();
    const auto& pt = transmitted_platen();
    history_.record(sim_, t, {{"force_incident_n", pi.compressive_force()}, {"force_transmitted_n", pt.compressive_force()},
                              {"displacement_incident_m", pi.axial_displacement()},
                              {"displacement_transmitted_m", pt.axial_displacement()}});
  }

  SplitHopkinsonBarParams params_;
  Sim sim_;
  std::unique_ptr<BarSystem> bars_;
  Vec3 axis_ = Vec3::UnitX();
  Vec3 face_lo_ = Vec3::Zero(), face_hi_ = Vec3::Zero();
  double gap_ = 0.0, length_ = 0.0, lateral_radius_ = 0.0;
  double dt_ = 0.0;
  int incident_ = 0, transmitted_ = 1, incident_gauge_ = 0, transmitted_gauge_ = 0;
  double k_limit_[2] = {0.0, 0.0};
  double k_usage_ = 0.0;
  double bars_initial_energy_ = 0.0;
  BarLayout layout_;
  std::vector<std::string> warnings_;
  double pulse_duration_ = 0.0, expected_arrival_ = 0.0, arrival_deadline_ = 0.0;
  double analysis_duration_ = 0.0, dem_duration_ = 0.0, tail_ = 0.0;
  double dem_start_ = std::numeric_limits<double>::quiet_NaN(), dem_end_ = std::numeric_limits<double>::quiet_NaN();
  std::uint64_t bar_steps_ = 0;
  std::size_t initial_bonds_ = 0;
  std::vector<SpecimenSample> samples_;
  observe::SpecimenHistory history_;
  Phase phase_ = Phase::waiting;
  double bars_end_ = std::numeric_limits<double>::infinity();
  double wall_seconds_ = 0.0;
  std::int64_t last_checkpoint_dem_step_ = -1;  ///< DEM step of the last checkpoint written or loaded (-1: none)
};

}  // namespace sfrcdem::shpb
