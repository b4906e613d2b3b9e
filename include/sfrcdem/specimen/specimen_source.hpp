#pragma once
// The specimen a run's config names (the compression, calibrate and shpb programs):
// config.specimen_file, a saved specimen (specimen.json of build_specimen or of an earlier run),
// or, when that is "", one built from config.specimen (a full SpecimenSpec, docs/specimen.md §2).
#include <chrono>
#include <filesystem>
#include <string>

#include "sfrcdem/core/error.hpp"
#include "sfrcdem/io/json_params.hpp"
#include "sfrcdem/io/specimen_spec_json.hpp"
#include "sfrcdem/specimen/builder.hpp"

namespace sfrcdem::specimen {

/// config.specimen_file: the saved specimen to load, or "" to build config.specimen.
inline std::string specimen_file_of(const io::Json& config) {
  const auto file = config.find("specimen_file");
  if (file == config.end() || !file->is_string())
    throw InputError("config.specimen_file must be a path (a string; \"\" to build the specimen)");
  return file->get<std::string>();
}

/// The spec of the specimen to build: config.specimen (errors name config.specimen.*).
inline SpecimenSpec specimen_spec_of(const io::Json& config) {
  return spec_from_json(io::required_object(config, "config", "specimen"), "config.specimen");
}

struct SpecimenSource {
  Specimen specimen;
  bool built = false;    ///< built here (then the run saves it with its outputs)
  double seconds = 0.0;  ///< wall time to build or load [s]
};

/// The config's specimen, loaded or built. `resumed_from` (not empty: a resumed run) is the
/// specimen the first run built and saved; it is loaded instead of building again, so a resumed
/// run goes on with the specimen its checkpoint belongs to.
inline SpecimenSource specimen_from_config(const io::Json& config, bool progress,
                                           const std::filesystem::path& resumed_from = {}) {
  const auto start = std::chrono::steady_clock::now();
  SpecimenSource out;
  std::string file = specimen_file_of(config);
  if (file.empty() && !resumed_from.empty()) file = resumed_from.string();
  if (!file.empty()) {
    out.specimen = load_specimen(file);
  } else {
    BuildOptions build;
    build.progress = progress;
    out.specimen = build_specimen(specimen_spec_of(config), build);
    out.built = true;
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

/// The specimen a run tested, as its results.json names it: where it came from, its particle
/// counts, the fractions its builder reached and the stress locked in when it was built.
inline io::Json summary_json(const SpecimenSource& source) {
  const Specimen& s = source.specimen;
  return {{"source", source.built ? "built" : "loaded"},
          {"particles", s.particles.size()},
          {"aggregates", s.aggregates.size()},
          {"fibers", s.fibers.size()},
          {"aggregate_volume_fraction", s.report.aggregate_volume_fraction.achieved},
          {"fiber_volume_fraction", s.report.fiber_volume_fraction.achieved},
          {"matrix_porosity", s.report.matrix_porosity.achieved},
          {"locked_in_mean_stress_pa", s.report.mean_stress}};
}

}  // namespace sfrcdem::specimen
