#pragma once
// The JSON config of an SHPB record (shpb/records_pipeline.hpp) and its results.json, with the
// keys of the shpb example's results where they mean the same (docs/shpb_records.md §2, §6).
//
//   {"description": "...",
//    "record": {"file": "run3.csv", "time_column": "time_s", "time_scale": 1.0},
//    "incident_bar": {"youngs_modulus_pa", "density_kg_m3", "diameter_m", "length_m",
//                     "gauge_position_m" (from the impact end), "poisson_ratio",
//                     "gauges": [{"column": "ch1", "unit": "volt", "sign": -1,
//                                 "bridge": {"kind": "quarter", "excitation_v": 5,
//                                            "gain": 100, "gauge_factor": 2.1}}, ...]},
//    "transmitted_bar": {the same, gauge_position_m from the specimen face, "quiet_far_end"},
//    "specimen": {"diameter_m", "length_m"},
//    "conditioning": {"baseline_end_s", "lowpass_cutoff_hz", "lowpass_order", "clip_min_run",
//                     "dead_signal_to_noise"},
//    "picking": {"method": "robust" | "trigger_fraction" | "manual", "median_window_s",
//                "onset_fraction", "fit_to_fraction", "noise_multiple", "trigger_fraction",
//                "arrival_time_s"},
//    "dispersion": {"enabled": false},
//    "analysis": {"duration_s", "equilibrium_limit", "equilibrium_from_fraction"},
//    "static_strength": {"source": "none"} | {"source": "value", "value_pa", "note"}}
// record.file is relative to the config file's folder unless absolute. The bars, the specimen,
// the record file and every gauge (column, unit, bridge constants) are required; in the other
// objects an absent key keeps its default (the struct's). Unknown keys, wrong types and values
// out of range are InputErrors naming the full path (config.incident_bar.gauges[1].bridge.gain).
// A gauge's unit is "strain", "microstrain" or "volt" (then "bridge" is required; the full
// bridge takes ν from its bar); sign is +1 or −1 (default +1).
#include <filesystem>
#include <initializer_list>
#include <limits>
#include <string>
#include <tuple>
#include <vector>

#include "sfrcdem/core/error.hpp"
#include "sfrcdem/io/json_params.hpp"
#include "sfrcdem/shpb/records_pipeline.hpp"
#include "sfrcdem/version.hpp"

namespace sfrcdem::io {

/// A parsed records config.
struct ShpbRecordsConfig {
  std::string description;
  std::filesystem::path record_file;
  shpb::RecordsSetup setup;
  std::string static_strength_source = "none";  ///< "none" or "value"
  std::string static_strength_note;
};

namespace records_json_detail {
inline Json without(const Json& j, std::initializer_list<const char*> keys) {
  Json out = j;
  for (const char* k : keys) out.erase(k);
  return out;
}
// The JSON names of the config's enums.
inline constexpr EnumNames<shpb::ChannelUnit, 3> kChannelUnits{
    {{"strain", shpb::ChannelUnit::strain}, {"microstrain", shpb::ChannelUnit::microstrain}, {"volt", shpb::ChannelUnit::volt}}};
inline constexpr EnumNames<shpb::BridgeKind, 3> kBridgeKinds{
    {{"quarter", shpb::BridgeKind::quarter}, {"half", shpb::BridgeKind::half}, {"full", shpb::BridgeKind::full}}};
inline constexpr EnumNames<shpb::PickMethod, 3> kPickMethods{{{"robust", shpb::PickMethod::robust},
                                                               {"trigger_fraction", shpb::PickMethod::trigger_fraction},
                                                               {"manual", shpb::PickMethod::manual}}};

struct BridgeNumbers {
  double excitation = 0.0, gain = 0.0, gauge_factor = 0.0;
  static constexpr auto fields() {
    using detail::Bound;
    using detail::field;
    using P = BridgeNumbers;
    return std::tuple{field("excitation_v", &P::excitation, Bound::positive, "V"),
                      field("gain", &P::gain, Bound::positive, "-"),
                      field("gauge_factor", &P::gauge_factor, Bound::positive, "-")};
  }
  void validate(std::string_view context = "") const { detail::check_fields(*this, context); }
};

inline shpb::GaugeChannel gauge(const Json& j, const std::string& path, double poisson_ratio) {
  require_keys(j, path, {"column", "unit", "sign", "bridge"});
  shpb::GaugeChannel g;
  g.column = required_string(j, path, "column");
  if (g.column.empty()) throw InputError(path + ".column must name a column of the record");
  g.unit = read_enum(required_member(j, path, "unit"), path + ".unit", kChannelUnits);
  if (j.contains("sign")) {
    const double s = number(j, path, "sign");
    if (s != 1.0 && s != -1.0) throw InputError(path + ".sign must be 1 or -1, got " + sfrcdem::detail::format_value(s));
    g.sign = s;
  }
  if (g.unit == shpb::ChannelUnit::volt) {
    const Json& b = required_object(j, path, "bridge");
    const std::string bp = path + ".bridge";
    g.bridge.kind = read_enum(required_member(b, bp, "kind"), bp + ".kind", kBridgeKinds);
    const auto n = params_from_json<BridgeNumbers>(without(b, {"kind"}), bp, {}, true);
    g.bridge.excitation = n.excitation;
    g.bridge.gain = n.gain;
    g.bridge.gauge_factor = n.gauge_factor;
    g.bridge.poisson_ratio = poisson_ratio;
    g.bridge.validate(bp + ".");
  } else if (j.contains("bridge")) {
    throw InputError(path + ".bridge is only for unit \"volt\" (this gauge records " + enum_name(g.unit, kChannelUnits) + ")");
  }
  return g;
}

inline void bar(const Json& root, const std::string& path, const std::string& key, bool transmitted,
                shpb::RecordBarParams& params, std::vector<shpb::GaugeChannel>& gauges,
                std::vector<std::string>& contexts, bool* quiet) {
  const Json& j = required_object(root, path, key);
  const std::string p = path + "." + key;
  params = params_from_json<shpb::RecordBarParams>(without(j, {"gauges", "quiet_far_end"}), p, {}, true);
  if (transmitted) {
    const auto it = j.find("quiet_far_end");
    if (it == j.end()) throw InputError(p + ".quiet_far_end is missing (true for a non-reflecting far end)");
    *quiet = read_bool(*it, p + ".quiet_far_end");
  } else if (j.contains("quiet_far_end")) {
    throw InputError(p + ".quiet_far_end is not a known key (the transmitted bar's far end only)");
  }
  const auto g = j.find("gauges");
  if (g == j.end()) throw InputError(p + ".gauges is missing (the record's channels on this bar)");
  if (!g->is_array() || g->empty()) throw InputError(p + ".gauges must be a non-empty array of gauge channels");
  for (std::size_t i = 0; i < g->size(); ++i) {
    const std::string gp = p + ".gauges[" + std::to_string(i) + "]";
    gauges.push_back(gauge((*g)[i], gp, params.poisson_ratio));
    contexts.push_back(gp);
  }
}
}  // namespace records_json_detail

/// Reads a records config (header comment); `path` prefixes messages ("config"), `base_dir` is
/// where a relative record file is found.
inline ShpbRecordsConfig shpb_records_config_from_json(const Json& j, const std::string& path = "config",
                                                       const std::filesystem::path& base_dir = {}) {
  using namespace records_json_detail;
  require_keys(j, path, {"description", "record", "incident_bar", "transmitted_bar", "specimen", "conditioning",
                         "picking", "dispersion", "analysis", "static_strength"});
  ShpbRecordsConfig c;
  if (j.contains("description")) c.description = required_string(j, path, "description");
  shpb::RecordsSetup& s = c.setup;
  s.context = path + ".";
  {
    const Json& r = required_object(j, path, "record");
    const std::string rp = path + ".record";
    require_keys(r, rp, {"file", "time_column", "time_scale"});
    const std::filesystem::path file = required_string(r, rp, "file");
    if (file.empty()) throw InputError(rp + ".file must name the record file");
    c.record_file = file.is_absolute() || base_dir.empty() ? file : base_dir / file;
    if (r.contains("time_column")) s.time_column = required_string(r, rp, "time_column");
    if (r.contains("time_scale")) {
      s.time_scale = number(r, rp, "time_scale");
      require_positive(rp + ".time_scale", s.time_scale);
    }
  }
  bar(j, path, "incident_bar", false, s.incident_bar, s.incident_channels, s.incident_contexts, nullptr);
  bar(j, path, "transmitted_bar", true, s.transmitted_bar, s.transmitted_channels, s.transmitted_contexts,
      &s.transmitted_quiet_far_end);
  s.specimen = params_from_json<shpb::RecordSpecimenParams>(required_object(j, path, "specimen"), path + ".specimen", {}, true);
  s.conditioning = params_from_json<shpb::ConditioningParams>(optional_object(j, path, "conditioning"),
                                                              path + ".conditioning");
  {
    const Json pj = optional_object(j, path, "picking");
    const std::string pp = path + ".picking";
    // The keys of two field tables in one object: each goes to the table that has it.
    reject_unknown_keys(pj, pp, [](std::string_view key) {
      return key == "method" || has_field<shpb::PickingParams>(key) || has_field<shpb::FrontPickParams>(key);
    });
    Json own = Json::object(), robust = Json::object();
    for (const auto& [key, value] : pj.items()) {
      if (has_field<shpb::PickingParams>(key)) own[key] = value;
      else if (has_field<shpb::FrontPickParams>(key)) robust[key] = value;
    }
    if (const Json* m = find_member(pj, "method")) s.picking.method = read_enum(*m, pp + ".method", kPickMethods);
    if (s.picking.method == shpb::PickMethod::manual && !pj.contains("arrival_time_s"))
      throw InputError(pp + ".arrival_time_s is missing (method \"manual\" takes the front from it)");
    s.picking.robust = params_from_json<shpb::FrontPickParams>(robust, pp);
    const shpb::PickingParams numbers = params_from_json<shpb::PickingParams>(own, pp, s.picking);
    s.picking.trigger_fraction = numbers.trigger_fraction;
    s.picking.arrival_time = numbers.arrival_time;
  }
  {
    const Json d = optional_object(j, path, "dispersion");
    const std::string dp = path + ".dispersion";
    require_keys(d, dp, {"enabled"});
    if (const Json* e = find_member(d, "enabled")) s.dispersion_correction = read_bool(*e, dp + ".enabled");
  }
  s.analysis = params_from_json<shpb::RecordAnalysisOptions>(optional_object(j, path, "analysis"), path + ".analysis");
  {
    const Json f = optional_object(j, path, "static_strength");
    const std::string fp = path + ".static_strength";
    const std::string source = f.contains("source") ? required_string(f, fp, "source") : "none";
    if (source == "none") {
      require_keys(f, fp, {"source"});
    } else if (source == "value") {
      require_keys(f, fp, {"source", "value_pa", "note"});
      s.static_strength = number(f, fp, "value_pa");
      require_positive(fp + ".value_pa", s.static_strength);
      c.static_strength_note = f.contains("note") ? required_string(f, fp, "note") : "";
      if (c.static_strength_note.empty())
        throw InputError(fp + ".note must say where the value comes from (e.g. the lab's compression test)");
    } else {
      throw InputError(fp + ".source must be \"none\" or \"value\", got \"" + source + "\"");
    }
    c.static_strength_source = source;
  }
  return c;
}

/// A summary under the keys the shpb example uses.
inline Json summary_to_json(const shpb::SpecimenSummary& s) {
  return {{"peak_stress_pa", s.peak_stress},
          {"time_at_peak_s", s.time_at_peak},
          {"strain_at_peak", s.strain_at_peak},
          {"strain_rate_at_peak_per_s", s.strain_rate_at_peak},
          {"plateau_strain_rate_per_s", s.plateau_strain_rate},
          {"plateau_start_time_s", s.plateau_start_time},
          {"max_equilibrium_r_before_peak", s.max_equilibrium_factor},
          {"equilibrium_time_s", s.equilibrium_time},
          {"dif", s.dif}};
}

/// results.json of a processed record.
inline Json shpb_records_results_json(const ShpbRecordsConfig& c, const shpb::RecordsAnalysis& a, const Json& config) {
  const shpb::SpecimenSummary& s3 = a.waves.three_wave;
  const bool dif = c.setup.static_strength > 0;
  Json channels = Json::array();
  for (const auto& ch : a.channels) {
    Json runs = Json::array();
    for (const auto& r : ch.flat_runs)
      runs.push_back({{"kind", r.kind == shpb::FlatKind::stuck ? "stuck" : "clipped"},
                      {"start_s", a.incident_gauge.time[r.first]},
                      {"samples", r.length},
                      {"value", r.value}});
    channels.push_back({{"column", ch.column}, {"bar", ch.bar}, {"config", ch.context}, {"baseline", ch.baseline},
                        {"noise_rms", ch.noise_rms}, {"noise_rms_strain", ch.noise_rms_strain},
                        {"peak_strain", ch.peak_strain}, {"flat_runs", runs}});
  }
  const shpb::FrontPick& p = a.robust_pick;
  return {
      {"sfrcdem_version", version_string},
      {"config", config},
      {"stress_measure", "three-wave (gauges); two-wave values under their own key"},
      {"peak_stress_pa", s3.peak_stress},
      {"strain_at_peak", s3.strain_at_peak},
      {"strain_rate_per_s", a.strain_rate},
      {"strain_rate_definition", "plateau: mean rate from 10 % of the peak stress to the peak (docs/shpb.md §5)"},
      {"strain_rate_at_peak_per_s", s3.strain_rate_at_peak},
      {"max_equilibrium_r_before_peak", s3.max_equilibrium_factor},
      {"equilibrium_time_s", s3.equilibrium_time},
      {"static_strength_pa", dif ? Json(c.setup.static_strength) : Json(nullptr)},
      {"static_strength_source", c.static_strength_source},
      {"dif_reported", dif},
      {"static_strength_note", c.static_strength_note},
      {"dif", a.dif},
      {"dif_ceb_fip_1990", a.dif_ceb_fip_1990},
      {"dif_fib_mc2010", a.dif_fib_mc2010},
      {"dif_tedesco_ross_1998", a.dif_tedesco_ross_1998},
      {"three_wave", summary_to_json(s3)},
      {"two_wave", summary_to_json(a.waves.two_wave)},
      {"record",
       {{"file", c.record_file.string()},
        {"samples", a.samples},
        {"sample_interval_s", a.sample_interval},
        {"baseline_window_end_s", a.baseline_end},
        {"incident_noise_rms_strain", a.incident_noise_rms},
        {"transmitted_noise_rms_strain", a.transmitted_noise_rms},
        {"channels", channels}}},
      {"picking",
       {{"method", std::string(shpb::pick_method_name(a.method))},
        {"incident_arrival_time_s", a.arrival_time},
        {"face_arrival_time_s", a.waves.face_arrival_time},
        {"robust_arrival_time_s", p.arrival_time},
        {"robust_foot_time_s", p.foot_time},
        {"robust_fit_window_s", {p.fit_start, p.fit_end}},
        {"incident_peak_strain", p.peak},
        {"incident_peak_time_s", p.peak_time},
        {"trigger_fraction_arrival_time_s", a.trigger_fraction_arrival}}},
      {"conditioning",
       {{"lowpass_cutoff_hz", c.setup.conditioning.lowpass_cutoff},
        {"lowpass_order", c.setup.conditioning.lowpass_order},
        {"lowpass", c.setup.conditioning.lowpass_cutoff > 0 ? "zero-phase Butterworth (forward-backward)" : "off"}}},
      {"dispersion",
       {{"corrected", a.dispersion_corrected},
        {"model", a.dispersion_corrected ? "Pochhammer-Chree first mode, phase only (docs/shpb_records.md §5)" : "none"},
        {"incident_poisson_ratio", c.setup.incident_bar.poisson_ratio},
        {"transmitted_poisson_ratio", c.setup.transmitted_bar.poisson_ratio}}},
      {"numerics",
       {{"analysis_window_s", a.waves.duration},
        {"analysis_window_lead_s", a.window_lead},
        {"sample_interval_s", a.sample_interval}}},
      {"warnings", a.warnings},
  };
}

}  // namespace sfrcdem::io
