// shpb — split-Hopkinson-pressure-bar test of an SFRC specimen (docs/shpb.md §8).
// The config (io/shpb_config_json.hpp; the default is data/shpb_default_config.json, a small
// SFRC1 disc at about 110 1/s): the specimen is built by the specimen builder from config.specimen (a full SpecimenSpec,
// docs/specimen.md §2: aggregates, fibres, matrix, seed) or loaded from config.specimen_file
// (a specimen.json written by build_specimen or by an earlier run of this program), bonded with
// the contact groups of config.groups ("calibrated", "study" as printed, io/group_table_json.hpp;
// or a group table in that JSON form over the phases [matrix, aggregate, fiber]), and put between
// finite-difference bars (shpb/split_hopkinson_bar.hpp) along its axis (z). The lateral surface
// is free; the platens are the only walls.
//
//   shpb [config.json] [--out DIR] [--threads N] [--quiet] [--print-default-config]
//        [--checkpoint-every SECONDS] [--resume]
// A long run checkpoints to DIR/checkpoint.bin every SECONDS of wall time (default 600) and on
// SIGINT/SIGTERM (then exits with 128 + the signal); --resume continues it from there with the specimen the first run saved (DIR/specimen.json,
// or config.specimen_file) and the same config: the result is the uninterrupted one, bit for bit.
// Writes DIR/results.json, DIR/gauges.csv (gauge strains), DIR/history.csv (stress, strain,
// strain rate, forces and R on the face clock), DIR/specimen.csv (platen forces, velocities,
// displacements, crack, bond and contact counts per DEM step), DIR/specimen_history.csv (every
// history_stride DEM steps: contacts, bonds and cracks by group and mode, the energy ledger by
// kind, the absorbed energy by phase, core contacts, fragments, fibre stress; docs/measurements.md),
// DIR/fiber_bonds.csv, fragments.csv and damage_section.csv (the end state), DIR/vtk/ (VTK frames
// at the platen strains of config.vtk and at the end) and, for a built specimen,
// DIR/specimen.json + specimen.bin + specimen.vtu (the specimen as tested, reloadable with
// "specimen_file"). The DIF is against config.static_strength: by default the UCS of the
// quasi-static compression test of the same mix and groups (lab/static_strength.hpp), never a
// number nobody measured (docs/shpb.md §8.4).
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <sfrcdem/io/atomic_file.hpp>
#include <sfrcdem/io/shpb_config_json.hpp>
#include <sfrcdem/io/vtk_series.hpp>
#include <sfrcdem/lab/specimen_outputs.hpp>
#include <sfrcdem/io/static_strength_json.hpp>
#include <sfrcdem/sfrcdem.hpp>
#include <sfrcdem/shpb/specimen_test.hpp>
#include <sfrcdem/shpb/specimen_test_frames.hpp>
#include <sfrcdem/specimen/specimen_source.hpp>

#include "example_cli.hpp"

using namespace sfrcdem;
using io::Json;

namespace {

int run(const examples::Options& opt) {
  const auto wall_start = std::chrono::steady_clock::now();
  const Json config = io::read_shpb_config(opt.config_path);
  io::ShpbSetup setup = io::shpb_setup_from_json(config);
  shpb::SplitHopkinsonBarParams sp = setup.sp;

  // 1. The specimen: built (the seven steps of docs/specimen.md §1) or loaded; a resumed run
  // takes the one its first run saved.
  const std::filesystem::path out(opt.out_dir);
  const std::filesystem::path checkpoint = out / "checkpoint.bin";
  if (opt.resume && !std::filesystem::exists(checkpoint))
    throw InputError("--resume: no checkpoint " + checkpoint.string() + " (run without --resume first)");
  const specimen::SpecimenSource source =
      specimen::specimen_from_config(config, !opt.quiet, opt.resume ? out / "specimen.json" : std::filesystem::path());
  const specimen::Specimen& s = source.specimen;
  sp.specimen_area = s.spec.domain.section_area();
  const lab::StaticStrength fcs =
      io::static_strength_from_json(io::required_object(config, "config", "static_strength"), "config.static_strength",
                                     s.spec, setup.groups, out / "static_strength.json", !opt.quiet);
  sp.static_strength = fcs.known() ? fcs.value : 0.0;  // 0: no DIF
  sp.validate("config.");
  if (source.built) {
    specimen::save_specimen(s, out / "specimen.json");
    specimen::write_vtu(s, out / "specimen.vtu");
  }

  // 2. Bonds and contact laws by group (Table 1), the platens as the only walls. The DEM's phase
  // clock costs ten clock reads per coupled step (of milliseconds): on, so results.json can say
  // where the time went.
  shpb::SpecimenTestSimulation sim = shpb::make_specimen_test_simulation(s, std::move(setup.groups), setup.platen_law);
  const shpb::BondsBefore bonds{sim.bond_count(), sim.bond_count_by_group()};
  if (!opt.quiet)
    std::fprintf(stderr, "shpb: specimen of %zu particles (%zu aggregates, %zu fibres) %s in %.1f s; %zu bonds\n",
                 s.particles.size(), s.aggregates.size(), s.fibers.size(), source.built ? "built" : "loaded", source.seconds,
                 bonds.total);
  sim.options().time_phases = true;

  // 3. The bars around it, and the test.
  shpb::SpecimenTest test(sp, std::move(sim));
  test.set_specimen_probe(specimen::specimen_probe(s, sp.axis));  // core contacts, fragments, fibre stress
  if (!opt.quiet)
    std::fprintf(stderr, "shpb: dt %.4g s (Courant %.5f), bars %d + %d cells, pulse %.4g s, specimen window %.4g s\n",
                 test.time_step(), test.courant_number(), test.incident_bar().cell_count(),
                 test.transmitted_bar().cell_count(), test.pulse_duration(), test.specimen_duration());
  if (opt.resume) {
    test.load_checkpoint(checkpoint);
    if (!opt.quiet)
      std::fprintf(stderr, "shpb: resumed from %s at DEM step %llu\n", checkpoint.string().c_str(),
                   static_cast<unsigned long long>(test.dem_steps()));
  }
  // VTK frames (docs/measurements.md §4) at the platen strains of config.vtk, into DIR/vtk.
  shpb::SpecimenTestFrames frames(config.contains("vtk") ? io::frame_schedule_from_json(config.at("vtk"), "config.vtk")
                                                         : io::FrameSchedule{},
                                  out / "vtk", s, sp.axis);
  if (opt.resume) frames.resume(test);
  shpb::ShpbRunOptions ro;
  ro.progress = !opt.quiet;
  ro.print_warnings = true;
  ro.checkpoint_path = checkpoint;
  ro.checkpoint_interval_s = opt.checkpoint_interval_s;
  const core::StopOnSignal stop_on_signal;  // SIGINT/SIGTERM: checkpoint at the next step, then exit
  const shpb::SplitHopkinsonResult r = test.run([&](const shpb::SpecimenTest& t) { frames.observe(t); }, ro);
  frames.finish(test);

  // 4. Outputs: the records, and results.json (the test's, with this run's config and sources).
  shpb::write_records(test, r.waves, out);
  Json results = shpb::results_json(test, r, bonds);
  const double wall_total = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  results.update({{"sfrcdem_version", version_string},
                  {"config", config},
                  {"specimen_end", lab::write_specimen_outputs(test.specimen(), test.history(), out)},
                  {"resumed", opt.resume},
                  {"wall_time_s", {{"specimen", source.seconds}, {"shpb", test.wall_seconds()}, {"total", wall_total}}}});
  results.update(io::static_strength_results_json(fcs));
  results["specimen"].update(specimen::summary_json(source));
  results["specimen"]["specimen_file"] = config.at("specimen_file");
  // The DEM steps' wall time by phase (this process's steps); the rest of wall_time_s.shpb is
  // the bars, the records and the checkpoints.
  results["numerics"].update({{"threads_requested", opt.threads},
                              {"threads_used", core::threads_used(opt.threads)},
                              {"dem_phase_times_s", examples::phase_times_json(test.specimen().phase_times())}});
  io::write_file_atomically(out / "results.json", results.dump(2) + "\n");
  std::filesystem::remove(checkpoint);  // the outputs are complete: nothing left to resume
  if (!opt.quiet) {
    const shpb::SpecimenSummary& s3 = r.waves.three_wave;
    std::printf("shpb: %zu particles, peak %.4g MPa at strain %.4g, plateau rate %.4g 1/s, max R before peak %.3f, "
                "DIF %.3f (f_cs %.4g MPa; CEB %.3f, MC2010 %.3f, T&R %.3f), %zu cracks, %.1f s; wrote %s\n",
                s.particles.size(), s3.peak_stress / 1e6, s3.strain_at_peak, r.strain_rate, s3.max_equilibrium_factor,
                r.dif, r.static_strength / 1e6, r.dif_ceb_fip_1990, r.dif_fib_mc2010, r.dif_tedesco_ross_1998,
                test.specimen().cracks().size(), wall_total, opt.out_dir.c_str());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return examples::run_example("shpb", io::shpb_default_config(), "out/shpb", argc, argv, run, /*checkpointing=*/true);
}
