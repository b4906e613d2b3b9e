#pragma once
// The static strength f_cs a dynamic increase factor is measured against: DIF = dynamic peak /
// quasi-static UCS of the same material (docs/study.md §7; docs/shpb.md §6). Three sources, each
// recorded with the DIF so a reader knows what the ratio means:
//  - computed: the uniaxial compression test (lab/uniaxial_compression.hpp) of the same mix — the
//    SHPB specimen's spec (seed, aggregates, fibres, matrix) in a cylinder of its diameter and
//    height_ratio × that diameter — with the same contact groups;
//  - results_file: the `ucs_pa` of a compression results.json (examples/compression) whose mix
//    and group table are checked to be the same as the SHPB's (else refused);
//  - value: a number the user gives with a note saying where it comes from (e.g. the lab).
// There is no default number: without a source the DIF is not reported.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>

#include "sfrcdem/io/atomic_file.hpp"
#include "sfrcdem/io/group_table_json.hpp"
#include "sfrcdem/lab/uniaxial_compression.hpp"
#include "sfrcdem/specimen/builder.hpp"

namespace sfrcdem::lab {

struct StaticStrength {
  double value = std::numeric_limits<double>::quiet_NaN();  ///< f_cs [Pa]; NaN: no source
  std::string source = "none";                               ///< "computed", "results_file", "value" or "none"
  std::string note;                                          ///< what the number is, in words
  io::Json details = io::Json::object();                     ///< the test's summary, the file, ...
  bool known() const { return std::isfinite(value) && value > 0; }
};

/// The mix of `spec` cast in a cylinder of its own diameter (or the smaller box side) and
/// height_ratio times that: same seed, aggregates, fibres and matrix.
inline specimen::SpecimenSpec compression_cylinder_of(const specimen::SpecimenSpec& spec, double height_ratio) {
  require_positive("static_strength.height_ratio", height_ratio);
  specimen::SpecimenSpec c = spec;
  const double d = spec.domain.shape == specimen::DomainShape::cylinder
                       ? spec.domain.diameter
                       : std::min(spec.domain.size.x(), spec.domain.size.y());
  c.domain.shape = specimen::DomainShape::cylinder;
  c.domain.diameter = d;
  c.domain.height = height_ratio * d;
  c.description = "compression cylinder of the mix of: " + spec.description;
  return c;
}

/// The mix of a spec in comparable form: the spec's JSON without its domain and description.
inline io::Json mix_of(const specimen::SpecimenSpec& spec) {
  io::Json j = specimen::to_json(spec);
  j.erase("domain");
  j.erase("description");
  return j;
}

/// f_cs computed: the compression test of the mix of `spec` (compression_cylinder_of) with `groups`.
inline StaticStrength computed_static_strength(const specimen::SpecimenSpec& spec, const specimen::SpecimenGroups& groups,
                                               double height_ratio, const UniaxialCompressionParams& test,
                                               bool progress = false) {
  const specimen::SpecimenSpec cyl = compression_cylinder_of(spec, height_ratio);
  specimen::BuildOptions b;
  b.progress = progress;
  const specimen::Specimen s = specimen::build_specimen(cyl, b);
  const UniaxialCompressionResult r = uniaxial_compression(s, groups, test);
  StaticStrength out;
  out.value = r.ucs;
  out.source = "computed";
  char note[256];
  std::snprintf(note, sizeof note,
                "UCS of the quasi-static compression test of the same mix and groups: %.4g mm x %.4g mm cylinder, %zu "
                "particles, %.4g 1/s",
                1e3 * cyl.domain.diameter, 1e3 * cyl.domain.height, s.particles.size(), r.platen_speed / r.initial_gap);
  out.note = note;
  out.details = to_json(r, false);
  out.details["specimen"] = specimen::to_json(cyl);
  out.details["mix"] = mix_of(spec);
  out.details["groups"] = io::group_table_to_json(groups);
  return out;
}

/// f_cs from a compression results.json; refused unless its mix and groups are those given.
inline StaticStrength static_strength_from_results(const std::filesystem::path& file, const specimen::SpecimenSpec& spec,
                                                   const specimen::SpecimenGroups& groups, const std::string& path) {
  std::ifstream in(file);
  if (!in) throw InputError(path + ": cannot read " + file.string() + " (run the compression test of the mix first)");
  io::Json j;
  try {
    j = io::Json::parse(std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()));
  } catch (const io::Json::exception& e) {
    throw InputError(path + ": " + file.string() + " is not JSON (" + e.what() + ")");
  }
  if (!j.contains("ucs_pa") || !j.at("ucs_pa").is_number() || !j.contains("config"))
    throw InputError(path + ": " + file.string() + " is not a compression results.json (no ucs_pa or config)");
  const io::Json& c = j.at("config");
  if (!c.contains("specimen") || !c.contains("groups"))
    throw InputError(path + ": " + file.string() + " does not say which mix it tested (no config.specimen)");
  // A loaded specimen's mix is the spec its specimen.json carries; a built one's, config.specimen.
  io::Json tested = c.at("specimen");
  std::string tested_path = file.string() + ": config.specimen";
  if (c.contains("specimen_file") && c.at("specimen_file").is_string() && !c.at("specimen_file").get<std::string>().empty()) {
    const std::filesystem::path sf = c.at("specimen_file").get<std::string>();
    std::ifstream sin(sf);
    const io::Json meta = sin ? io::Json::parse(sin, nullptr, false) : io::Json();
    if (meta.is_discarded() || !meta.is_object() || !meta.contains("spec"))
      throw InputError(path + ": " + file.string() + " tested the specimen " + sf.string() +
                       ", which cannot be read to check its mix");
    tested = meta.at("spec");
    tested_path = sf.string() + ": spec";
  }
  if (mix_of(specimen::spec_from_json(tested, tested_path)) != mix_of(spec))
    throw InputError(path + ": " + file.string() + " tested another mix (seed, aggregate, fiber or matrix differ)");
  if (io::group_table_to_json(io::study_or_group_table(c.at("groups"), path + ".groups")) != io::group_table_to_json(groups))
    throw InputError(path + ": " + file.string() + " used another contact group table");
  StaticStrength out;
  out.value = j.at("ucs_pa").get<double>();
  out.source = "results_file";
  out.note = "UCS read from " + file.string() + " (compression test of the same mix and groups)";
  out.details = {{"file", file.string()}, {"ucs_pa", out.value}};
  if (j.contains("strain_at_peak")) out.details["strain_at_peak"] = j.at("strain_at_peak");
  if (j.contains("youngs_modulus_pa")) out.details["youngs_modulus_pa"] = j.at("youngs_modulus_pa");
  return out;
}

/// A value the user states, with where it comes from.
inline StaticStrength given_static_strength(double value, const std::string& note, const std::string& path) {
  require_positive(path + ".value_pa", value);
  if (note.empty()) throw InputError(path + ".note must say where the value comes from (e.g. the lab test)");
  StaticStrength out;
  out.value = value;
  out.source = "value";
  out.note = note;
  out.details = {{"value_pa", value}};
  return out;
}

inline io::Json to_json(const StaticStrength& s) {
  return {{"value_pa", s.known() ? io::Json(s.value) : io::Json(nullptr)},
          {"source", s.source},
          {"note", s.note},
          {"details", s.details}};
}

/// config.static_strength of an SHPB run (io/shpb_config_json.hpp) → f_cs for the DIF:
/// {"source": "compression", "results_file", "height_ratio", "test"} computes it with the
/// compression test of the same mix (kept in `cache` and reused while the mix, groups and test
/// are the same: the test is deterministic) or, with a results_file, reads it from that test's
/// results.json; {"source": "value", "value_pa", "note"} takes a stated value; {"source":
/// "none"} reports no DIF. Errors name `path` (e.g. "config.static_strength").
inline StaticStrength static_strength_from_json(const io::Json& j, const std::string& path, const specimen::SpecimenSpec& mix,
                                                const specimen::SpecimenGroups& groups, const std::filesystem::path& cache,
                                                bool progress) {
  if (!j.contains("source") || !j.at("source").is_string())
    throw InputError(path + ".source must be \"compression\", \"value\" or \"none\"");
  const std::string source = j.at("source").get<std::string>();
  if (source == "none") {
    io::require_keys(j, path, {"source"});
    return {};
  }
  if (source == "value") {
    io::require_keys(j, path, {"source", "value_pa", "note"});
    if (!j.contains("note") || !j.at("note").is_string()) throw InputError(path + ".note must be a string");
    return given_static_strength(io::number(j, path, "value_pa"), j.at("note").get<std::string>(), path);
  }
  if (source != "compression")
    throw InputError(path + ".source must be \"compression\", \"value\" or \"none\", got \"" + source + "\"");
  io::require_keys(j, path, {"source", "results_file", "height_ratio", "test"});
  const std::string file = j.contains("results_file") && j.at("results_file").is_string() ? j.at("results_file").get<std::string>() : "";
  if (!file.empty()) return static_strength_from_results(file, mix, groups, path + ".results_file");
  double ratio = 2.0;
  if (j.contains("height_ratio")) {
    ratio = io::number(j, path, "height_ratio");
    require_positive(path + ".height_ratio", ratio);
  }
  UniaxialCompressionParams defaults;
  defaults.progress = progress;
  const UniaxialCompressionParams test =
      uniaxial_params_from_json(j.contains("test") ? j.at("test") : io::Json::object(), path + ".test", defaults);
  UniaxialCompressionParams quiet_test = test;
  quiet_test.progress = false;  // progress lines do not change the result
  const io::Json key = {{"mix", mix_of(mix)}, {"groups", io::group_table_to_json(groups)}, {"height_ratio", ratio},
                        {"test", io::params_to_json(quiet_test)}};
  if (!cache.empty() && std::filesystem::exists(cache)) {
    std::ifstream in(cache);
    const io::Json old = io::Json::parse(in, nullptr, false);
    if (!old.is_discarded() && old.contains("key") && old.at("key") == key) {
      StaticStrength f;
      f.value = old.at("value_pa").get<double>(), f.source = "computed";
      f.note = old.at("note").get<std::string>() + " (reused from " + cache.string() + ")";
      f.details = old.at("details");
      return f;
    }
  }
  if (progress) std::fprintf(stderr, "static strength: the compression test of the same mix\n");
  const StaticStrength f = computed_static_strength(mix, groups, ratio, test, progress);
  if (!cache.empty()) {
    io::Json saved = to_json(f);
    saved["key"] = key;
    io::write_file_atomically(cache, saved.dump(1) + "\n");
  }
  return f;
}

}  // namespace sfrcdem::lab
