// compression — virtual quasi-static uniaxial compression (UCS) test of a specimen
// (lab/uniaxial_compression.hpp, docs/lab.md §1).
// The specimen is built by the specimen builder from config.specimen (a full SpecimenSpec,
// docs/specimen.md §2) or loaded from config.specimen_file, bonded with the contact groups of
// config.groups ("calibrated": docs/calibration.md; "study": the study's tables as printed; or a table in the JSON form of
// io/group_table_json.hpp), optionally rescaled by config.scaling (lab/calibration.hpp:
// scale_groups — e.g. the factors a calibration found), and compressed between two platens
// along its axis (z) with the parameters of config.test (UniaxialCompressionParams: JSON keys =
// field names, plus "platen_contact" (linear-law parameters) and "itz_group").
//
//   compression [config.json] [--out DIR] [--threads N] [--quiet] [--print-default-config]
//               [--checkpoint-every SECONDS] [--resume]
// A long run checkpoints to DIR/checkpoint.bin every SECONDS of wall time (default 600) and on
// SIGINT/SIGTERM (then exits with 128 + the signal); --resume continues it from there, to the
// same results bit for bit, with the specimen the first run used.
// Writes DIR/results.json (E, ν, UCS, strain at peak, ITZ broken fraction, cracks and bonds by
// group, energy ledger by group, the config and the version), DIR/stress_strain.csv (one row
// per sample: strain, stresses, lateral strain, cracks and intact bonds per group),
// DIR/specimen_history.csv (the same samples: contacts, bonds and cracks by group and mode, the
// energy ledger by kind, the absorbed energy by phase, core contacts, fragments, fibre stress;
// docs/measurements.md), DIR/fiber_bonds.csv, fragments.csv and damage_section.csv (the end
// state), DIR/vtk/ (VTK frames at the strains of config.vtk and at the end) and, for a built
// specimen, DIR/specimen.json + specimen.bin (reloadable with "specimen_file").
//
// Default (data/compression_default_config.json): the small SFRC1 cylinder of examples/build_specimen (Ø20 × 40 mm, 30 % of 4–8 mm
// aggregates, 1 % of 12 mm fibres, about 10 800 particles) with the calibrated groups
// (data/calibrated_groups.json, docs/calibration.md), bonded stress free, at 6.25 1/s to 50 %
// of the peak after it: a concrete-like curve (docs/calibration.md §4). "groups": "study" runs
// the study's table as printed (UCS ≈ 350 MPa on mortar: docs/lab.md §4).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include <sfrcdem/core/stop_request.hpp>
#include <sfrcdem/data/compression_default_config.hpp>
#include <sfrcdem/io/atomic_file.hpp>
#include <sfrcdem/io/calibration_json.hpp>
#include <sfrcdem/io/group_table_json.hpp>
#include <sfrcdem/io/vtk_series.hpp>
#include <sfrcdem/lab/specimen_outputs.hpp>
#include <sfrcdem/lab/uniaxial_compression.hpp>
#include <sfrcdem/specimen/specimen_source.hpp>
#include <sfrcdem/version.hpp>

#include "example_cli.hpp"

using namespace sfrcdem;
using io::Json;

namespace {

int run(const examples::Options& opt) {
  const auto wall_start = std::chrono::steady_clock::now();
  const Json config = io::read_config(data::compression_default_config_json, opt.config_path, {"specimen", "groups", "scaling"});
  io::require_keys(config, "config", {"description", "specimen", "specimen_file", "groups", "scaling", "test", "vtk"});
  const specimen::SpecimenGroups groups = io::scaled_groups_from_json(
      io::study_or_group_table(config.at("groups"), "config.groups"), io::required_object(config, "config", "scaling"),
      "config.scaling");
  lab::UniaxialCompressionParams defaults;
  defaults.progress = !opt.quiet;
  const lab::UniaxialCompressionParams test =
      io::uniaxial_params_from_json(io::required_object(config, "config", "test"), "config.test", defaults);

  // 1. The specimen: built or loaded; a resumed run takes the one its first run saved.
  const std::filesystem::path out(opt.out_dir), checkpoint = out / "checkpoint.bin";
  if (opt.resume && !std::filesystem::exists(checkpoint))
    throw InputError("--resume: no checkpoint " + checkpoint.string() + " (run without --resume first)");
  const specimen::SpecimenSource source =
      specimen::specimen_from_config(config, !opt.quiet, opt.resume ? out / "specimen.json" : std::filesystem::path());
  const specimen::Specimen& s = source.specimen;
  if (source.built) specimen::save_specimen(s, out / "specimen.json");
  if (!opt.quiet)
    std::fprintf(stderr, "compression: specimen of %zu particles (%zu aggregates, %zu fibres, %zu bonds) %s in %.1f s\n",
                 s.particles.size(), s.aggregates.size(), s.fibers.size(), s.bonds.size(),
                 source.built ? "built" : "loaded", source.seconds);

  // 2. The test.
  lab::UniaxialCompression t(s, groups, test);
  if (!opt.quiet)
    std::fprintf(stderr, "compression: gap %.4g m, area %.4g m2, platen speed %.4g m/s (%.4g 1/s)\n", t.initial_gap(),
                 t.area(), t.platen_speed(), t.platen_speed() / t.initial_gap());
  if (opt.resume) {
    t.load_checkpoint(checkpoint);
    if (!opt.quiet) std::fprintf(stderr, "compression: resumed from %s at step %llu\n", checkpoint.string().c_str(),
                                 static_cast<unsigned long long>(t.steps_run()));
  }
  // VTK frames (docs/measurements.md §4) at the strains of config.vtk, into DIR/vtk.
  io::ScheduledFrames frames(config.contains("vtk") ? io::frame_schedule_from_json(config.at("vtk"), "config.vtk")
                                                    : io::FrameSchedule{},
                             out / "vtk", "compression");
  if (opt.resume) frames.resume(t.simulation().time(), t.axial_strain());
  const observe::SpecimenAxes axes = observe::specimen_axes(s.particles, Vec3::UnitZ());
  auto write_frame = [&] {
    const auto& sim = t.simulation();
    const io::VtkDisc platens[] = {
        {Vec3(axes.centre.x(), axes.centre.y(), sim.template boundary<0>().shape().point.z()), Vec3::UnitZ(), axes.radius, "bottom_platen"},
        {Vec3(axes.centre.x(), axes.centre.y(), sim.template boundary<1>().shape().point.z()), -Vec3::UnitZ(), axes.radius, "top_platen"}};
    frames.write(sim, s.fiber, platens);
  };
  lab::CompressionRunOptions ro;
  ro.on_sample = [&](const lab::CompressionSample& c) {
    if (frames.due(c.axial_strain)) write_frame();
  };
  ro.checkpoint_path = checkpoint;
  ro.checkpoint_interval_s = opt.checkpoint_interval_s;
  const core::StopOnSignal stop_on_signal;  // SIGINT/SIGTERM: checkpoint at the next step, then exit
  const lab::UniaxialCompressionResult r = t.run(ro);
  if (frames.at_end()) write_frame();

  // 3. Outputs.
  Json results = lab::to_json(r, false);
  results["sfrcdem_version"] = version_string;
  results["config"] = config;
  results["specimen"] = specimen::summary_json(source);
  results["specimen_end"] = lab::write_specimen_outputs(t.simulation(), r.history, out);
  results["resumed"] = opt.resume;
  results["threads_requested"] = opt.threads;
  results["threads_used"] = core::threads_used(opt.threads);
  results["wall_time_s"] = {{"specimen", source.seconds},
                            {"test", r.wall_seconds},
                            {"total", std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count()}};
  io::write_file_atomically(out / "stress_strain.csv", lab::curves_csv(r));
  io::write_file_atomically(out / "specimen_history.csv", r.history.csv());
  io::write_file_atomically(out / "results.json", results.dump(2) + "\n");
  std::filesystem::remove(checkpoint);  // the outputs are complete: nothing left to resume
  if (!opt.quiet) {
    std::printf("compression: %zu particles, E %.4g GPa, nu %.4f, UCS %.4g MPa at strain %.4g, ITZ broken at %.3g: ",
                s.particles.size(), r.youngs_modulus / 1e9, r.poisson_ratio, r.ucs / 1e6, r.strain_at_peak, r.itz_strain);
    if (std::isfinite(r.itz_broken_fraction)) std::printf("%.3f", r.itz_broken_fraction);
    else std::printf("n/a");
    std::printf(", %zu steps (%s), %.1f s; wrote %s\n", static_cast<std::size_t>(r.steps), r.stop_reason.c_str(),
                r.wall_seconds, opt.out_dir.c_str());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return examples::run_example("compression", data::compression_default_config_json, "out/compression", argc, argv, run,
                               /*checkpointing=*/true);
}
