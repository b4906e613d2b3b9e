#pragma once
// config.static_strength of an SHPB run (io/shpb_config_json.hpp): where the static strength f_cs
// of the DIF comes from (lab/static_strength.hpp), read with the one reader (io/json_params.hpp),
// and a compression test's results.json read back as such a source.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <string>

#include "sfrcdem/io/atomic_file.hpp"
#include "sfrcdem/io/group_table_json.hpp"
#include "sfrcdem/io/json_params.hpp"
#include "sfrcdem/io/specimen_spec_json.hpp"
#include "sfrcdem/io/uniaxial_compression_json.hpp"
#include "sfrcdem/lab/static_strength.hpp"

namespace sfrcdem::io {

/// The JSON in `file`, or nothing when it cannot be read or parsed (the caller says why it
/// wanted it); `unreadable`, when given, tells the two apart.
inline std::optional<Json> try_read_json_file(const std::filesystem::path& file, bool* unreadable = nullptr) {
  std::ifstream in(file);
  if (unreadable != nullptr) *unreadable = !in;
  if (!in) return std::nullopt;
  Json j = Json::parse(std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()), nullptr, false);
  if (j.is_discarded()) return std::nullopt;
  return j;
}

/// f_cs from a compression results.json; refused unless its mix and groups are those given.
/// Errors name `path` (the config key that gave the file) and the file.
inline lab::StaticStrength static_strength_from_results(const std::filesystem::path& file, const specimen::SpecimenSpec& spec,
                                                        const specimen::SpecimenGroups& groups, const std::string& path) {
  bool unreadable = false;
  const std::optional<Json> read = try_read_json_file(file, &unreadable);
  if (unreadable) throw InputError(path + ": cannot read " + file.string() + " (run the compression test of the mix first)");
  if (!read) throw InputError(path + ": " + file.string() + " is not JSON");
  const Json& j = *read;
  const Json* ucs = find_member(j, "ucs_pa");
  const Json* c = find_member(j, "config");
  if (!j.is_object() || ucs == nullptr || !ucs->is_number() || c == nullptr || !c->is_object())
    throw InputError(path + ": " + file.string() + " is not a compression results.json (no ucs_pa or config)");
  if (find_member(*c, "specimen") == nullptr || find_member(*c, "groups") == nullptr)
    throw InputError(path + ": " + file.string() + " does not say which mix it tested (no config.specimen)");
  // A loaded specimen's mix is the spec its specimen.json carries; a built one's, config.specimen.
  Json tested = c->at("specimen");
  std::string tested_path = file.string() + ": config.specimen";
  const Json* sf_json = find_member(*c, "specimen_file");
  if (sf_json != nullptr && sf_json->is_string() && !sf_json->get<std::string>().empty()) {
    const std::filesystem::path sf = sf_json->get<std::string>();
    const std::optional<Json> meta = try_read_json_file(sf);
    if (!meta || !meta->is_object() || !meta->contains("spec"))
      throw InputError(path + ": " + file.string() + " tested the specimen " + sf.string() +
                       ", which cannot be read to check its mix");
    tested = meta->at("spec");
    tested_path = sf.string() + ": spec";
  }
  if (lab::mix_of(specimen::spec_from_json(tested, tested_path)) != lab::mix_of(spec))
    throw InputError(path + ": " + file.string() + " tested another mix (seed, aggregate, fiber or matrix differ)");
  if (group_table_to_json(study_or_group_table(c->at("groups"), path + ".groups")) != group_table_to_json(groups))
    throw InputError(path + ": " + file.string() + " used another contact group table");
  lab::StaticStrength out;
  out.value = ucs->get<double>();
  out.source = "results_file";
  out.note = "UCS read from " + file.string() + " (compression test of the same mix and groups)";
  out.details = {{"file", file.string()}, {"ucs_pa", out.value}};
  for (const char* key : {"strain_at_peak", "youngs_modulus_pa"})
    if (const Json* v = find_member(j, key)) out.details[key] = *v;
  return out;
}

/// f_cs computed by lab::computed_static_strength, kept in the file `cache` under `key` and
/// reused while the key (mix, groups, test) is the same: the test is deterministic. A cache that
/// cannot be read, or holds another key, is computed again.
inline lab::StaticStrength cached_static_strength(const std::filesystem::path& cache, const Json& key, const auto& compute) {
  if (!cache.empty()) {
    const std::optional<Json> old = try_read_json_file(cache);
    const Json* value = old && old->is_object() ? find_member(*old, "value_pa") : nullptr;
    const Json* note = old && old->is_object() ? find_member(*old, "note") : nullptr;
    if (value != nullptr && value->is_number() && note != nullptr && note->is_string() && old->contains("details") &&
        old->contains("key") && old->at("key") == key) {
      lab::StaticStrength f;
      f.value = value->get<double>(), f.source = "computed";
      f.note = note->get<std::string>() + " (reused from " + cache.string() + ")";
      f.details = old->at("details");
      return f;
    }
  }
  const lab::StaticStrength f = compute();
  if (!cache.empty()) {
    Json saved = lab::to_json(f);
    saved["key"] = key;
    write_file_atomically(cache, saved.dump(1) + "\n");
  }
  return f;
}

/// config.static_strength → f_cs for the DIF:
/// {"source": "compression", "results_file", "height_ratio", "test"} computes it with the
/// compression test of the same mix (cached_static_strength in `cache`) or, with a
/// results_file, reads it from that test's results.json; {"source": "value", "value_pa", "note"}
/// takes a stated value; {"source": "none"} reports no DIF. Errors name `path` (e.g.
/// "config.static_strength").
inline lab::StaticStrength static_strength_from_json(const Json& j, const std::string& path, const specimen::SpecimenSpec& mix,
                                                     const specimen::SpecimenGroups& groups,
                                                     const std::filesystem::path& cache, bool progress) {
  require_object(j, path);
  enum class Source { compression, value, none };
  static constexpr EnumNames<Source, 3> sources{{{"compression", Source::compression}, {"value", Source::value}, {"none", Source::none}}};
  const Source source = read_enum(required_member(j, path, "source"), key_path(path, "source"), sources);
  if (source == Source::none) {
    require_keys(j, path, {"source"});
    return {};
  }
  if (source == Source::value) {
    require_keys(j, path, {"source", "value_pa", "note"});
    return lab::given_static_strength(number(j, path, "value_pa"), required_string(j, path, "note"), path);
  }
  require_keys(j, path, {"source", "results_file", "height_ratio", "test"});
  const std::string file = find_member(j, "results_file") ? required_string(j, path, "results_file") : "";
  if (!file.empty()) return static_strength_from_results(file, mix, groups, key_path(path, "results_file"));
  const double ratio = find_member(j, "height_ratio") ? number(j, path, "height_ratio") : 2.0;
  require_positive(key_path(path, "height_ratio"), ratio);
  lab::UniaxialCompressionParams defaults;
  defaults.progress = progress;
  const lab::UniaxialCompressionParams test =
      uniaxial_params_from_json(optional_object(j, path, "test"), key_path(path, "test"), defaults);
  lab::UniaxialCompressionParams quiet_test = test;
  quiet_test.progress = false;  // progress lines do not change the result
  const Json key = {{"mix", lab::mix_of(mix)}, {"groups", group_table_to_json(groups)}, {"height_ratio", ratio},
                    {"test", params_to_json(quiet_test)}};
  return cached_static_strength(cache, key, [&] {
    if (progress) std::fprintf(stderr, "static strength: the compression test of the same mix\n");
    return lab::computed_static_strength(mix, groups, ratio, test, progress);
  });
}

/// What a results.json says about the f_cs of its DIF: the value (null without one), its source
/// and note, whether a DIF was reported, and the source's details (lab::to_json).
inline Json static_strength_results_json(const lab::StaticStrength& fcs) {
  return {{"static_strength_pa", fcs.known() ? Json(fcs.value) : Json(nullptr)},
          {"static_strength_source", fcs.source},
          {"dif_reported", fcs.known()},
          {"static_strength_note", fcs.note},
          {"static_strength", lab::to_json(fcs)}};
}

}  // namespace sfrcdem::io
