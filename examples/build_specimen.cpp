// build_specimen — build a four-phase SFRC specimen (matrix balls, polyhedral aggregate clumps,
// steel fibres, ITZ bonds) by the study's seven steps, and store it for the lab tests.
//
//   build_specimen [config.json] [--out DIR] [--threads N] [--quiet] [--print-default-config]
// The config is a specimen spec (include/sfrcdem/specimen/specimen_spec.hpp, read by
// include/sfrcdem/io/specimen_spec_json.hpp; docs/specimen.md);
// keys it leaves out take the embedded default's values. Writes into DIR (default
// out/build_specimen):
//   results.json    the specimen report, volume fractions as {"target", "achieved"}, the config
//                   it ran with and the sfrcdem version
//   specimen.json   the saved specimen's metadata, with specimen.bin its binary state
//                   (specimen::load_specimen reads them back bit for bit)
//   specimen.vtu    the particles for ParaView (radius, phase, body, fiber)
// The embedded default is a small SFRC1 cylinder (1 % fibres, 30 % aggregate), 20 mm × 40 mm, that
// builds in well under a minute on one core; examples/configs/specimen_study_37x75_sfrc<k>.json
// are the study's specimens.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include <sfrcdem/data/compression_default_config.hpp>
#include <sfrcdem/io/atomic_file.hpp>
#include <sfrcdem/io/json_params.hpp>
#include <sfrcdem/io/specimen_spec_json.hpp>
#include <sfrcdem/specimen/builder.hpp>
#include <sfrcdem/version.hpp>

#include "example_cli.hpp"

using namespace sfrcdem;
using io::Json;

namespace {

// The embedded default is compression's specimen (data/compression_default_config.json), so the
// specimen built first is the one the default test loads.
const std::string kDefaultConfig = Json::parse(data::compression_default_config_json).at("specimen").dump(2);

/// The mould's keys depend on its shape (diameter and height, or size), so a config's domain
/// replaces the default's; the spec reader then rejects unknown keys at every level, so a typo
/// in the config is an error, not a default.
int run(const examples::Options& opt) {
  const Json config = examples::read_config(kDefaultConfig, opt.config_path, {"domain"});
  const specimen::SpecimenSpec spec = specimen::spec_from_json(config, "config");
  specimen::BuildOptions build;
  build.progress = !opt.quiet;
  const specimen::Specimen s = specimen::build_specimen(spec, build);

  const std::filesystem::path out(opt.out_dir);
  specimen::save_specimen(s, out / "specimen.json");
  specimen::write_vtu(s, out / "specimen.vtu");
  Json results = specimen::to_json(s.report);
  results["sfrcdem_version"] = version_string;
  // The engine runs (compaction, settling) use the threads; the growth packer
  // (specimen/static_packer.hpp) runs on one.
  results["threads_used"] = core::threads_used(opt.threads);
  results["config"] = specimen::to_json(spec);
  results["files"] = {{"specimen", "specimen.json"}, {"state", "specimen.bin"}, {"vtk", "specimen.vtu"}};
  io::write_file_atomically(out / "results.json", results.dump(2) + "\n");
  if (!opt.quiet) {
    std::fprintf(stderr, "%s", specimen::summary(s.report).c_str());
    std::fprintf(stderr, "wrote %s/results.json, specimen.json, specimen.bin, specimen.vtu\n", opt.out_dir.c_str());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return examples::run_example("build_specimen", kDefaultConfig, "out/build_specimen", argc, argv, run);
}
