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
// There is no default number: without a source the DIF is not reported. The sources are read
// from a config by io/static_strength_json.hpp.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <string>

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

}  // namespace sfrcdem::lab
