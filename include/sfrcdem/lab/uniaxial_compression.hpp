#pragma once
// Virtual quasi-static uniaxial compression test (UCS test) of a built specimen (docs/lab.md §1).
//
// The specimen (specimen::Specimen: cylinder or box, axis z) gets the bonds and contact laws of a
// group table (specimen::make_simulation) and two rigid planar platens (boundary::PlaneWall with
// the linear law) placed on its extreme particle surfaces, min(z − r) and max(z + r). The platens
// close at a prescribed speed v: each moves at v/2 toward the other (default, symmetric, so the
// specimen's centre stays put and the two end zones see the same history), or the top one alone
// at v (`top_platen_only`). The lateral surface is free. Integration: PFC's central-difference
// scheme with local non-viscous damping α (integrator::CentralDifference); α = 0.7 is PFC's
// default for quasi-static runs: it removes the kinetic energy of the loading waves so the
// specimen passes through a sequence of equilibria at a platen speed that a dashpot-only
// specimen would feel as dynamic. It does not change the static stiffness; it damps the
// post-peak fragment motion, so post-peak energies are those of a damped specimen.
//
// Seating stage: the builder's specimen comes out of its mould with a small locked-in stress
// (the linear parts of the bonded contacts keep their overlaps; the bonds are installed stress
// free), so once the mould is gone it expands a little. For `relax_steps` steps before loading
// the platens are servo walls (boundary::Servo) holding `seating_stress` (0 by default: they
// follow the specimen out), the specimen relaxes under local damping, and the test starts from
// there: H0, the lateral gauge's reference positions and the time origin of the loading are
// taken at the end of this stage. (Without it the first ~10 wave transits of the loading mix the
// relaxation into the curve: a jump of σ and ε_l at zero strain, a platen-force imbalance.)
//
// Definitions (all samples are taken every `record_interval` steps of the loading):
//   axial strain     ε_a = (H0 − gap)/H0, gap = z_top − z_bottom of the platens, H0 its initial
//                    value (compression positive). It includes the platen-contact compliance
//                    (like a test machine's cross-head reading): stiff platens keep that small.
//   axial stress     σ_a = ½(F_bottom + F_top)/A0, F the compressive normal force of the
//                    particles on each platen, A0 the nominal section (π D²/4, or size_x·size_y).
//   lateral strain   ε_l: from the outermost particles at mid-height (a circumferential gauge):
//                    particles whose surface is within `lateral_shell_thickness` of the lateral
//                    surface of the particle set and whose initial centre is in the middle
//                    `lateral_gauge_fraction` of the height. Cylinder: least-squares slope of the
//                    radial displacement on the initial radius, ε_l = Σρ₀Δρ/Σρ₀² (a uniform
//                    radial strain fits exactly; a rigid lateral shift cancels around the ring).
//                    Box: the same along x over the two x-face shells and along y over the two
//                    y-face shells, ε_l = ½(ε_x + ε_y). Extension positive.
//   E                least-squares slope of σ_a against ε_a over the pre-peak samples with
//                    σ_a ∈ [window_low, window_high]·UCS (default 10 %–50 %).
//   ν                least-squares slope of ε_l against ε_a over the same samples (with ε_a
//                    compression positive and ε_l extension positive, ν = −Δε_lat/Δε_ax in a
//                    tension-positive convention).
//   UCS              the largest σ_a sampled; strain at peak is its ε_a.
//   ITZ broken       1 − intact/initial bonds of group `itz_group` ("matrix-aggregate") at the
//                    first sample with ε_a ≥ `itz_strain` (default 0.25 %); NaN if not reached or
//                    if the specimen has no ITZ bonds.
// Stopping: ε_a ≥ max_axial_strain; or, once ε_a ≥ stop_min_axial_strain, a sample after the peak
// with σ_a ≤ post_peak_stress_fraction·UCS; or max_steps.
// Time step: dt = time_step_safety × the engine's critical estimate (bonds and platen contacts),
// re-estimated every `time_step_check_interval` steps and only ever lowered.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "sfrcdem/boundary/wall.hpp"
#include "sfrcdem/contact/linear.hpp"
#include "sfrcdem/core/error.hpp"
#include "sfrcdem/core/stop_request.hpp"
#include "sfrcdem/detail/fields.hpp"
#include "sfrcdem/integrator/central_difference.hpp"
#include "sfrcdem/io/atomic_file.hpp"
#include "sfrcdem/io/binary.hpp"
#include "sfrcdem/io/json_params.hpp"
#include "sfrcdem/io/sealed_file.hpp"
#include "sfrcdem/lab/lab_common.hpp"
#include "sfrcdem/lab/lateral_gauge.hpp"
#include "sfrcdem/lab/uniaxial_compression_params.hpp"
#include "sfrcdem/lab/uniaxial_compression_result.hpp"
#include "sfrcdem/observe/mean_stress.hpp"
#include "sfrcdem/observe/energy_ledger.hpp"
#include "sfrcdem/observe/specimen_history.hpp"
#include "sfrcdem/observe/progress.hpp"
#include "sfrcdem/specimen/specimen.hpp"

namespace sfrcdem::lab {

/// Checkpointing of a compression run (UniaxialCompression::run).
struct CompressionRunOptions {
  /// Checkpoints to this file while running, written atomically and sealed; empty = none.
  std::filesystem::path checkpoint_path;
  double checkpoint_interval_s = 600.0;      ///< wall seconds between checkpoints (> 0)
  std::uint64_t checkpoint_every_steps = 0;  ///< also every this many steps (0 = not by steps)
  /// Called after every sample of the loading (e.g. VTK frames at chosen strains; the test's
  /// simulation() is the state of that sample). Not called for the first sample, at the end of seating.
  std::function<void(const CompressionSample&)> on_sample;
};

/// The test: construct with a specimen, a group table and parameters; run() once.
class UniaxialCompression {
 public:
  using Platen = boundary::PlaneWall<contact::Linear>;
  using Sim = specimen::SpecimenSimulation<integrator::CentralDifference, Platen, Platen>;

  UniaxialCompression(const specimen::Specimen& s, specimen::SpecimenGroups groups, UniaxialCompressionParams params)
      : params_((params.validate("uniaxial_compression."), std::move(params))),
        domain_(s.spec.domain),
        sim_(make(s, std::move(groups), params_)) {
    z_bottom_ = sim_.template boundary<0>().shape().point.z();
    z_top_ = sim_.template boundary<1>().shape().point.z();
    h0_ = z_top_ - z_bottom_;
    area_ = nominal_area(domain_);
    speed_ = params_.axial_strain_rate > 0 ? params_.axial_strain_rate * h0_ : params_.platen_speed;
    run_.result.history.set_probe(specimen::specimen_probe(s, Vec3::UnitZ()));
  }

  Sim& simulation() { return sim_; }
  const Sim& simulation() const { return sim_; }
  const UniaxialCompressionParams& params() const { return params_; }
  double initial_gap() const { return h0_; }
  double area() const { return area_; }
  double platen_speed() const { return speed_; }
  /// (H0 − gap)/H0 of the platens now, H0 their gap when the loading started [-].
  double axial_strain() const {
    const double gap = sim_.template boundary<1>().shape().point.z() - sim_.template boundary<0>().shape().point.z();
    return (h0_ - gap) / h0_;
  }

  /// Runs the test (seating, then loading to the stop criterion). With opt.checkpoint_path it
  /// writes a checkpoint there every checkpoint_interval_s of wall time (and every
  /// checkpoint_every_steps steps), and on a stop request (SIGINT/SIGTERM, core/stop_request.hpp)
  /// at the next step boundary before throwing Interrupted. After load_checkpoint it continues
  /// from the saved step to the same result bit for bit.
  UniaxialCompressionResult run(const CompressionRunOptions& opt = {}) {
    if (run_.done) throw SimulationError("UniaxialCompression::run: already run (build a new test for another run)");
    if (!opt.checkpoint_path.empty())
      require(opt.checkpoint_interval_s > 0 && std::isfinite(opt.checkpoint_interval_s),
              "uniaxial_compression.checkpoint_interval_s", "> 0 and finite", opt.checkpoint_interval_s);
    const auto wall_start = std::chrono::steady_clock::now();
    auto last_checkpoint = wall_start;
    UniaxialCompressionResult& r = run_.result;
    const core::ParticleStore& p = sim_.particles();
    // Checkpoints and stop requests at step boundaries (a step of either stage).
    auto step_boundary = [&] {
      if (!opt.checkpoint_path.empty()) {
        const auto now = std::chrono::steady_clock::now();
        const bool by_steps = opt.checkpoint_every_steps > 0 && run_.step % opt.checkpoint_every_steps == 0;
        if (by_steps || std::chrono::duration<double>(now - last_checkpoint).count() >= opt.checkpoint_interval_s) {
          save_checkpoint(opt.checkpoint_path);
          last_checkpoint = now;
        }
      }
      if (core::stop_requested()) {
        if (!opt.checkpoint_path.empty()) save_checkpoint(opt.checkpoint_path);
        core::throw_if_stop_requested(
            "uniaxial_compression",
            "step " + std::to_string(run_.step) + (run_.loading ? " of the loading" : " of the seating stage"),
            opt.checkpoint_path.empty() ? std::string("no checkpoint was asked for, nothing saved")
                                        : "checkpoint written to " + opt.checkpoint_path.string() +
                                              " (continue with --resume)");
      }
    };

    if (!run_.started) {
      run_.started = true;
      for (const core::GroupEntry& g : sim_.groups().groups()) r.group_names.push_back(g.name);
      r.bonds_initial = sim_.bond_count_by_group();
      r.initial_gap = h0_, r.area = area_, r.platen_speed = speed_, r.particles = p.size();
      // Time step: half the bonded specimen's estimate for the first step (the platens find their
      // contacts in it), then the estimate with the platen contacts; afterwards only ever lowered.
      run_.dt = params_.time_step_safety * sim_.critical_time_step().critical * 0.5;
      // Seating stage (servo platens), then the loading from the relaxed state.
      if (params_.relax_steps > 0) {
        boundary::Servo servo;
        servo.target_stress = params_.seating_stress;
        servo.area = area_;
        servo.max_speed = std::max(10.0 * speed_, 0.2);
        sim_.template boundary<0>().set_servo(servo);
        sim_.template boundary<1>().set_servo(servo);
      }
    }
    sim_.options().time_step_safety = std::max(sim_.options().time_step_safety, params_.time_step_safety);
    r.itz_strain = params_.itz_strain;
    auto advance = [&] {
      sim_.step(run_.dt);
      ++run_.step;
      if (run_.step == 1) r.locked_in_stress = observe::mean_pressure(sim_, area_ * h0_);
      if (run_.step == 1 || run_.step % static_cast<std::uint64_t>(params_.time_step_check_interval) == 0) {
        const double est = params_.time_step_safety * sim_.critical_time_step().critical;
        if (est < run_.dt || run_.step == 1) run_.dt = est;
      }
    };

    // A guard that fails (observe/stability_guard.hpp) or any other error during the run says
    // where the last checkpoint that passed the guards is.
    try {
      while (!run_.loading && run_.step < static_cast<std::uint64_t>(params_.relax_steps)) {
        advance();
        step_boundary();
      }
      if (!run_.loading) start_loading();

      const auto max_steps = static_cast<std::uint64_t>(params_.max_steps);
      observe::Progress progress(params_.progress, 5.0);
      progress.start(static_cast<std::size_t>(std::min<double>(
          static_cast<double>(max_steps), std::ceil(params_.max_axial_strain / (speed_ / h0_) / run_.dt))),
          static_cast<std::size_t>(run_.step - run_.first));
      while (r.stop_reason.empty()) {
        // The ramp: speed ∝ time at the middle of the coming step, so the gap closes by ½·v·t²/t_r.
        if (run_.ramp_time > 0 && sim_.time() - t0_ < run_.ramp_time)
          set_loading_velocity(std::min(1.0, (sim_.time() - t0_ + 0.5 * run_.dt) / run_.ramp_time));
        advance();
        const std::uint64_t loading = run_.step - run_.first;
        const double strain = axial_strain();
        const bool at_end = strain >= params_.max_axial_strain || loading >= max_steps;
        if (loading % static_cast<std::uint64_t>(params_.record_interval) == 0 || at_end) {
          record_sample(r);
          const CompressionSample& s = r.samples.back();
          if (opt.on_sample) opt.on_sample(s);
          if (s.axial_stress > run_.peak) {
            run_.peak = s.axial_stress;
            r.peak_index = r.samples.size() - 1;
          }
          progress.update(static_cast<std::size_t>(loading), s.time);
          if (strain >= params_.max_axial_strain) r.stop_reason = "max_axial_strain";
          else if (loading >= max_steps) r.stop_reason = "max_steps";
          else if (params_.post_peak_stress_fraction > 0 && strain >= params_.stop_min_axial_strain && run_.peak > 0 &&
                   r.peak_index + 1 < r.samples.size() && s.axial_stress <= params_.post_peak_stress_fraction * run_.peak)
            r.stop_reason = "post_peak";
        }
        if (r.stop_reason.empty()) step_boundary();
      }
    } catch (const SimulationError& e) {
      throw SimulationError(std::string(e.what()) + "; " +
                            (opt.checkpoint_path.empty() || last_checkpoint_step_ < 0
                                 ? std::string("no checkpoint of this run holds a good state")
                                 : "the last good state is in " + opt.checkpoint_path.string() + " (step " +
                                       std::to_string(last_checkpoint_step_) + ")"));
    }
    run_.done = true;
    r.steps = run_.step - run_.first;
    r.time_step = run_.dt;
    analyse(r);
    std::size_t seated = 0, bonds = 0;
    for (std::size_t c : r.samples.front().cracks) seated += c;
    for (std::size_t b : r.bonds_initial) bonds += b;
    if (seated > 0.01 * static_cast<double>(bonds))
      r.warnings.push_back(std::to_string(seated) + " of " + std::to_string(bonds) +
                           " bonds broke in the seating stage, before any loading: the specimen's locked-in stress "
                           "(builder report mean_stress) is too high for its bond strengths; build it nearer the "
                           "jamming porosity (docs/specimen.md §2)");
    if (r.window_samples < 3)
      r.warnings.push_back("fewer than 3 samples in the E window: E and nu not measured (lower record_interval)");
    if (r.stop_reason == "max_steps") r.warnings.push_back("stopped at max_steps");
    if (r.stop_reason == "max_axial_strain" && params_.post_peak_stress_fraction > 0 && r.peak_index + 1 >= r.samples.size())
      r.warnings.push_back("the stress was still rising at max_axial_strain: the UCS is a lower bound");
    r.energy = sim_.energy();
    r.wall_seconds = run_.wall_seconds_before + std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    return std::move(r);
  }

  // ---- checkpoint -------------------------------------------------------------------------
  /// Writes the running test (the engine with its platens, the samples so far, the stage and
  /// the lateral gauge) atomically to `path`, sealed (io/sealed_file.hpp).
  void save_checkpoint(const std::filesystem::path& path) {
    if (run_.step > 0) sim_.check_stability(run_.dt);  // a checkpoint holds a good state or none
    std::ostringstream buffer(std::ios::binary);
    io::BinaryWriter w(buffer);
    w.string(checkpoint_signature());
    w.value(speed_), w.value(params_.ramp_strain), w.value(params_.record_interval), w.value(params_.relax_steps);
    w.value(z_bottom_), w.value(z_top_), w.value(h0_), w.value(t0_);
    w.value(run_.dt), w.value(run_.step), w.value(run_.first), w.value(run_.peak), w.value(run_.ramp_time);
    w.value(run_.started), w.value(run_.loading);
    w.value(run_.wall_seconds_before);
    const UniaxialCompressionResult& r = run_.result;
    w.vector(r.bonds_initial), w.value(r.initial_gap), w.value(r.locked_in_stress), w.value(r.relax_steps);
    w.value(r.seating_stress_bottom), w.value(r.seating_stress_top), w.value(r.lateral_gauge_particles);
    w.value(static_cast<std::uint64_t>(r.peak_index)), w.value(static_cast<std::uint64_t>(r.samples.size()));
    for (const CompressionSample& s : r.samples) {
      w.value(s.step), w.value(s.time), w.value(s.axial_strain), w.value(s.axial_stress), w.value(s.stress_bottom);
      w.value(s.stress_top), w.value(s.lateral_strain), w.vector(s.cracks), w.vector(s.bonds);
    }
    r.history.save(w);
    w.value(gauge_.cylinder), w.value(gauge_.cx), w.value(gauge_.cy), w.vector(gauge_.radial);
    w.vector(gauge_.x_shell), w.vector(gauge_.y_shell), w.vector(gauge_.r0), w.vector(gauge_.x0), w.vector(gauge_.y0);
    sim_.save(w);
    if (!w.ok()) throw SimulationError("uniaxial_compression: cannot serialise checkpoint " + path.string());
    io::write_file_atomically(path, io::seal(io::kCompressionCheckpoint, buffer.str()));
    last_checkpoint_step_ = static_cast<std::int64_t>(run_.step);
  }
  /// Reads a checkpoint of a test built the same way (same specimen, groups and parameters);
  /// run() then continues from it. Refused before any state is touched if the file is not a
  /// sealed compression checkpoint (corrupt, truncated, another version).
  void load_checkpoint(const std::filesystem::path& path) {
    if (run_.started) throw SimulationError("uniaxial_compression: load_checkpoint on a test that has already run");
    std::istringstream in(io::read_sealed_file(io::kCompressionCheckpoint, path), std::ios::binary);
    io::BinaryReader rd(in, path.string());
    rd.expect(checkpoint_signature());
    double speed = 0, ramp = 0;
    int record = 0, relax = 0;
    rd.value(speed), rd.value(ramp), rd.value(record), rd.value(relax);
    if (speed != speed_ || ramp != params_.ramp_strain || record != params_.record_interval || relax != params_.relax_steps)
      rd.fail("it was written by a test with other parameters (platen speed " + sfrcdem::detail::format_value(speed) +
              " m/s, here " + sfrcdem::detail::format_value(speed_) + " m/s; or ramp_strain, record_interval, "
              "relax_steps differ)");
    RunState s;
    rd.value(z_bottom_), rd.value(z_top_), rd.value(h0_), rd.value(t0_);
    rd.value(s.dt), rd.value(s.step), rd.value(s.first), rd.value(s.peak), rd.value(s.ramp_time);
    rd.value(s.started), rd.value(s.loading), rd.value(s.wall_seconds_before);
    UniaxialCompressionResult& r = s.result;
    rd.vector(r.bonds_initial), rd.value(r.initial_gap), rd.value(r.locked_in_stress), rd.value(r.relax_steps);
    rd.value(r.seating_stress_bottom), rd.value(r.seating_stress_top), rd.value(r.lateral_gauge_particles);
    std::uint64_t peak_index = 0, n = 0;
    rd.value(peak_index), rd.value(n);
    // Each sample takes at least its 7 numbers: a count beyond the bytes left is refused before
    // anything is allocated, and so is a peak that is not one of the samples.
    if (n > (std::uint64_t{1} << 32) || n > rd.remaining() / (7 * sizeof(double)))
      rd.fail("implausible sample count " + std::to_string(n));
    if (peak_index >= std::max<std::uint64_t>(n, 1)) rd.fail("the peak is not one of the samples");
    r.samples.resize(static_cast<std::size_t>(n));
    for (CompressionSample& c : r.samples) {
      rd.value(c.step), rd.value(c.time), rd.value(c.axial_strain), rd.value(c.axial_stress), rd.value(c.stress_bottom);
      rd.value(c.stress_top), rd.value(c.lateral_strain), rd.vector(c.cracks), rd.vector(c.bonds);
    }
    r.peak_index = static_cast<std::size_t>(peak_index);
    r.history.load(rd);
    if (r.history.rows() != r.samples.size())
      rd.fail("the specimen history has " + std::to_string(r.history.rows()) + " rows for " +
              std::to_string(r.samples.size()) + " samples");
    rd.value(gauge_.cylinder), rd.value(gauge_.cx), rd.value(gauge_.cy), rd.vector(gauge_.radial);
    rd.vector(gauge_.x_shell), rd.vector(gauge_.y_shell), rd.vector(gauge_.r0), rd.vector(gauge_.x0), rd.vector(gauge_.y0);
    sim_.load(rd);
    const std::size_t particles = sim_.particles().size();
    const bool gauge_built = !gauge_.r0.empty() || !gauge_.x0.empty() || !gauge_.y0.empty();  // not before loading
    if (gauge_built && (gauge_.r0.size() != particles || gauge_.x0.size() != particles || gauge_.y0.size() != particles))
      rd.fail("the lateral gauge does not match the particle count");
    if (!gauge_built && (!gauge_.radial.empty() || !gauge_.x_shell.empty() || !gauge_.y_shell.empty()))
      rd.fail("the lateral gauge has shells but no initial positions");
    for (const auto* shell : {&gauge_.radial, &gauge_.x_shell, &gauge_.y_shell})
      for (std::uint32_t i : *shell)
        if (i >= particles) rd.fail("the lateral gauge names a particle that is not in the specimen");
    for (const CompressionSample& c : r.samples)
      if (c.bonds.size() != sim_.groups().groups().size() || c.cracks.size() != c.bonds.size() * kCrackModes)
        rd.fail("a sample's crack and bond counts do not match the contact groups");
    if (!r.bonds_initial.empty() && r.bonds_initial.size() != sim_.groups().groups().size())
      rd.fail("the initial bond counts do not match the contact groups");
    for (const core::GroupEntry& g : sim_.groups().groups()) r.group_names.push_back(g.name);
    r.area = area_, r.platen_speed = speed_, r.particles = sim_.particles().size();
    r.lateral_gauge_particles = gauge_.size();
    s.result.history.share_probe(run_.result.history);
    run_ = std::move(s);
    last_checkpoint_step_ = static_cast<std::int64_t>(run_.step);
  }
  /// Steps run so far (seating and loading).
  std::uint64_t steps_run() const { return run_.step; }

 private:
  /// The progress of run(), kept in the test so a checkpoint can carry it.
  struct RunState {
    UniaxialCompressionResult result;  ///< samples so far and the seating figures
    double dt = 0.0, peak = -1e300, ramp_time = 0.0;
    std::uint64_t step = 0, first = 0;  ///< steps run; the step the loading started at
    bool started = false, loading = false, done = false;
    double wall_seconds_before = 0.0;  ///< wall time of the runs before a resume [s]
  };

  /// End of the seating stage: H0, the time origin, the ramp, the lateral gauge, the first sample.
  void start_loading() {
    UniaxialCompressionResult& r = run_.result;
    const core::ParticleStore& p = sim_.particles();
    r.relax_steps = run_.step;
    r.seating_stress_bottom = sim_.template boundary<0>().normal_stress(area_);
    r.seating_stress_top = sim_.template boundary<1>().normal_stress(area_);
    z_bottom_ = sim_.template boundary<0>().shape().point.z();
    z_top_ = sim_.template boundary<1>().shape().point.z();
    h0_ = z_top_ - z_bottom_;
    t0_ = sim_.time();
    run_.ramp_time = 2.0 * params_.ramp_strain * h0_ / speed_;
    set_loading_velocity(run_.ramp_time > 0 ? 0.0 : 1.0);
    r.initial_gap = h0_;
    double mean_r = 0;
    for (std::size_t i = 0; i < p.size(); ++i) mean_r += p.radius[i];
    mean_r /= std::max<std::size_t>(1, p.size());
    const double shell = params_.lateral_shell_thickness > 0 ? params_.lateral_shell_thickness : 2.0 * mean_r;
    const double zc = 0.5 * (z_bottom_ + z_top_), half = 0.5 * params_.lateral_gauge_fraction * h0_;
    gauge_.build(p, domain_, shell, zc - half, zc + half);
    r.lateral_gauge_particles = gauge_.size();
    record_sample(r);
    run_.peak = -1e300;
    run_.first = run_.step;
    run_.loading = true;
  }

  static std::string checkpoint_signature() { return "sfrcdem-compression-2"; }  // the engine adds its own

 private:
  static Sim make(const specimen::Specimen& s, specimen::SpecimenGroups groups, const UniaxialCompressionParams& p) {
    const core::ParticleStore& ps = s.particles;
    if (ps.size() == 0) throw InputError("uniaxial_compression: the specimen has no particles");
    double lo = 1e300, hi = -1e300;
    for (std::size_t i = 0; i < ps.size(); ++i) {
      lo = std::min(lo, ps.z[i] - ps.radius[i]);
      hi = std::max(hi, ps.z[i] + ps.radius[i]);
    }
    boundary::Plane bottom{Vec3(0, 0, lo), Vec3::UnitZ()};
    boundary::Plane top{Vec3(0, 0, hi), -Vec3::UnitZ()};
    return specimen::make_simulation(s, std::move(groups), integrator::CentralDifference(p.local_damping),
                                     Platen(bottom, p.platen_contact, "bottom_platen"),
                                     Platen(top, p.platen_contact, "top_platen"));
  }

  UniaxialCompressionParams params_;
  specimen::DomainSpec domain_;
  Sim sim_;
  double z_bottom_ = 0, z_top_ = 0, h0_ = 0, area_ = 0, speed_ = 0, t0_ = 0;
  uniaxial_detail::LateralGauge gauge_;
  RunState run_;
  std::int64_t last_checkpoint_step_ = -1;  ///< step of the last checkpoint written or loaded (-1: none)

  /// Platen velocities at `fraction` of the loading speed.
  void set_loading_velocity(double fraction) {
    const double v = fraction * speed_;
    if (params_.top_platen_only) {
      sim_.template boundary<0>().set_velocity(Vec3::Zero());
      sim_.template boundary<1>().set_velocity(Vec3(0, 0, -v));
    } else {
      sim_.template boundary<0>().set_velocity(Vec3(0, 0, 0.5 * v));
      sim_.template boundary<1>().set_velocity(Vec3(0, 0, -0.5 * v));
    }
  }

  /// A sample of the curves and the same instant's row of the specimen history.
  void record_sample(UniaxialCompressionResult& r) {
    r.samples.push_back(sample());
    const CompressionSample& s = r.samples.back();
    r.history.record(sim_, s.time, {{"axial_strain", s.axial_strain}, {"axial_stress_pa", s.axial_stress},
                                    {"lateral_strain", s.lateral_strain}});
  }

  CompressionSample sample() const {
    CompressionSample s;
    s.step = sim_.step_count();
    s.time = sim_.time() - t0_;
    s.axial_strain = axial_strain();
    s.stress_bottom = sim_.template boundary<0>().normal_stress(area_);
    s.stress_top = sim_.template boundary<1>().normal_stress(area_);
    s.axial_stress = 0.5 * (s.stress_bottom + s.stress_top);
    s.lateral_strain = gauge_.strain(sim_.particles());
    s.cracks = crack_counts(sim_.cracks());
    s.bonds = sim_.bond_count_by_group();
    return s;
  }

  void analyse(UniaxialCompressionResult& r) const {
    const auto& S = r.samples;
    const CompressionSample& pk = S[r.peak_index];
    r.ucs = pk.axial_stress;
    r.strain_at_peak = pk.axial_strain;
    r.time_at_peak = pk.time;
    r.cracks_at_peak = pk.cracks;
    r.cracks_at_end = S.back().cracks;
    std::vector<double> e, s, l;
    double worst = 0.0, sum = 0.0;
    std::size_t counted = 0;
    for (std::size_t k = 0; k <= r.peak_index; ++k) {
      const double sig = S[k].axial_stress;
      if (sig >= params_.window_low * r.ucs && sig <= params_.window_high * r.ucs) {
        e.push_back(S[k].axial_strain), s.push_back(sig), l.push_back(S[k].lateral_strain);
      }
      if (sig >= params_.window_low * r.ucs && sig > 0) {
        const double d = std::abs(S[k].stress_top - S[k].stress_bottom) / sig;
        worst = std::max(worst, d), sum += d, ++counted;
      }
    }
    if (counted > 0) r.max_platen_imbalance_before_peak = worst, r.mean_platen_imbalance_before_peak = sum / counted;
    r.window_samples = e.size();
    if (e.size() >= 3) {
      const LineFit fs = fit_line(e, s), fl = fit_line(e, l);
      r.youngs_modulus = fs.slope;
      r.modulus_fit_r2 = fs.r2;
      r.poisson_ratio = fl.slope;
    }
    for (const CompressionSample& c : S)
      if (c.axial_stress >= 0.1 * r.ucs) {
        r.bonds_broken_before_10_percent_of_peak = 0;
        for (std::size_t n : c.cracks) r.bonds_broken_before_10_percent_of_peak += n;
        break;
      }
    // ITZ broken fraction at itz_strain.
    std::size_t g = r.group_names.size();
    for (std::size_t k = 0; k < r.group_names.size(); ++k)
      if (r.group_names[k] == params_.itz_group) g = k;
    if (g < r.group_names.size() && r.bonds_initial[g] > 0)
      for (const CompressionSample& c : S)
        if (c.axial_strain >= params_.itz_strain) {
          r.itz_broken_fraction = 1.0 - static_cast<double>(c.bonds[g]) / static_cast<double>(r.bonds_initial[g]);
          break;
        }
  }
};

/// Runs the test once (see UniaxialCompression).
inline UniaxialCompressionResult uniaxial_compression(const specimen::Specimen& s, specimen::SpecimenGroups groups,
                                                      const UniaxialCompressionParams& params) {
  UniaxialCompression test(s, std::move(groups), params);
  return test.run();
}

}  // namespace sfrcdem::lab
