#pragma once
// The calibration's configs from JSON (examples calibrate, calibrate_chain and compression's
// "scaling"; docs/lab.md §3, docs/calibration.md): lists of group names, scaling factors,
// macro targets and the chain's parameters, all through the field-table reader
// (io/json_params.hpp), so every key is checked and every error names its JSON path.
#include <string>
#include <vector>

#include "sfrcdem/core/error.hpp"
#include "sfrcdem/io/json_params.hpp"
#include "sfrcdem/lab/calibration.hpp"
#include "sfrcdem/io/uniaxial_compression_json.hpp"
#include "sfrcdem/lab/calibration_chain.hpp"

namespace sfrcdem::io {

/// A JSON array of contact-group names.
inline std::vector<std::string> group_names_from_json(const Json& v, const std::string& path) {
  std::vector<std::string> out;
  read_array(v, path, "an array of group names", [&](const Json& e, const std::string& at) {
    if (!e.is_string()) throw InputError(path + " must be an array of group names (" + at + " is not a string)");
    out.push_back(e.get<std::string>());
  });
  return out;
}

/// Key readers for the three group lists of a GroupScaling.
inline auto group_list_key(std::string_view key, std::vector<std::string>& out) {
  return key_reader(key, [&out](const Json& v, const std::string& where) { out = group_names_from_json(v, where); });
}

/// A calibration stage (config.stage of calibrate): "modulus_groups", "strength_groups",
/// "stiffness_ratio_groups" (lists of group names) and "fit_stiffness_ratio"; all four required.
inline lab::GroupScaling calibration_stage_from_json(const Json& j, const std::string& path) {
  require_object(j, path);
  for (const char* key : {"modulus_groups", "strength_groups", "stiffness_ratio_groups", "fit_stiffness_ratio"})
    (void)required_member(j, path, key);
  lab::GroupScaling s;
  read_object(j, path, s, group_list_key("modulus_groups", s.modulus_groups),
              group_list_key("strength_groups", s.strength_groups),
              group_list_key("stiffness_ratio_groups", s.stiffness_ratio_groups));
  return s;
}

/// A table rescaled as a config says (config.scaling of compression): the three group lists
/// (absent: none) and the MicroScaling factors (absent: 1, 1, and κ 0 = left as the table has
/// it). Every group named must be in `groups`.
inline specimen::SpecimenGroups scaled_groups_from_json(const specimen::SpecimenGroups& groups, const Json& j,
                                                        const std::string& path) {
  require_object(j, path);
  lab::GroupScaling sel;
  sel.modulus_groups.clear(), sel.strength_groups.clear(), sel.stiffness_ratio_groups.clear();
  lab::MicroScaling s;
  s.stiffness_ratio = 0.0;
  read_object(j, path, s, group_list_key("modulus_groups", sel.modulus_groups),
              group_list_key("strength_groups", sel.strength_groups),
              group_list_key("stiffness_ratio_groups", sel.stiffness_ratio_groups));
  s.validate(path + ".");
  sel.set_stiffness_ratio = s.stiffness_ratio > 0;
  lab::require_groups(groups, sel.modulus_groups, path + ".modulus_groups");
  lab::require_groups(groups, sel.strength_groups, path + ".strength_groups");
  lab::require_groups(groups, sel.stiffness_ratio_groups, path + ".stiffness_ratio_groups");
  return lab::scale_groups(groups, sel, s);
}

/// The chain's parameters from its config (calibrate_chain): fibre modulus target, the mortar
/// and concrete targets, the mortar start, the pull-out targets, the fibre-tension, pull-out
/// and compression test parameters.
inline lab::CalibrationChainParams calibration_chain_params_from_json(const Json& config, bool progress) {
  lab::CalibrationChainParams p;
  const Json& fm = required_object(config, "config", "fiber_modulus");
  require_keys(fm, "config.fiber_modulus", {"target", "tolerance"});
  p.fiber_modulus = number(fm, "config.fiber_modulus", "target");
  p.fiber_modulus_tolerance = number(fm, "config.fiber_modulus", "tolerance");
  p.mortar = params_from_json<lab::CalibrationTargets>(required_object(config, "config", "mortar_targets"),
                                                       "config.mortar_targets");
  p.concrete = params_from_json<lab::CalibrationTargets>(required_object(config, "config", "concrete_targets"),
                                                         "config.concrete_targets");
  p.mortar_start = params_from_json<lab::MicroScaling>(required_object(config, "config", "mortar_start"),
                                                       "config.mortar_start", {}, /*required=*/true);
  const Json& pt = required_object(config, "config", "pullout_targets");
  require_keys(pt, "config.pullout_targets", {"shear_strength", "tolerance", "max_iterations", "start_factor"});
  p.pullout_shear_strength = number(pt, "config.pullout_targets", "shear_strength");
  p.pullout_tolerance = number(pt, "config.pullout_targets", "tolerance");
  p.pullout_max_iterations = read_integer<int>(required_member(pt, "config.pullout_targets", "max_iterations"),
                                               "config.pullout_targets.max_iterations");
  p.pullout_start_factor = number(pt, "config.pullout_targets", "start_factor");
  p.fiber_tension = params_from_json<lab::FiberTensionParams>(required_member(config, "config", "fiber_tension"),
                                                              "config.fiber_tension");
  p.pullout = params_from_json<lab::PullOutParams>(required_member(config, "config", "pullout"), "config.pullout");
  lab::UniaxialCompressionParams test_defaults;
  test_defaults.progress = progress;
  p.test = uniaxial_params_from_json(required_object(config, "config", "test"), "config.test", test_defaults);
  p.progress = progress;
  p.validate();
  return p;
}

}  // namespace sfrcdem::io
