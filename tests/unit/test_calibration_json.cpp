// The calibration configs read from JSON (io/calibration_json.hpp) and the programs' defaults
// (data/*_default_config.json): a config's scaling gives the same table as lab::scale_groups
// with the same selection and factors, absent keys keep their documented meaning, and every
// bad value is an InputError naming its full JSON path.
#include <doctest/doctest.h>

#include <string>

#include "sfrcdem/data/calibrate_chain_default_config.hpp"
#include "sfrcdem/data/calibrate_default_config.hpp"
#include "sfrcdem/data/compression_default_config.hpp"
#include "sfrcdem/io/calibration_json.hpp"
#include "sfrcdem/io/config_file.hpp"
#include "sfrcdem/io/group_table_json.hpp"
#include "support/errors.hpp"
#include "support/group_params.hpp"

using namespace sfrcdem;
using namespace sfrcdem::testing;
using io::Json;

TEST_CASE("calibration JSON: config.scaling is lab::scale_groups of the same selection and factors") {
  const specimen::SpecimenGroups base = io::study_group_table();
  const Json j = Json::parse(R"({"modulus_groups": ["matrix-matrix"], "strength_groups": ["matrix-aggregate"],
                                 "stiffness_ratio_groups": ["matrix-matrix"], "modulus_factor": 2.0,
                                 "strength_factor": 0.25, "stiffness_ratio": 3.0})");
  const specimen::SpecimenGroups t = io::scaled_groups_from_json(base, j, "config.scaling");
  lab::GroupScaling sel;
  sel.modulus_groups = {"matrix-matrix"}, sel.strength_groups = {"matrix-aggregate"};
  sel.stiffness_ratio_groups = {"matrix-matrix"};
  const specimen::SpecimenGroups expected = lab::scale_groups(base, sel, {2.0, 0.25, 3.0});
  CHECK(io::group_table_to_json(t) == io::group_table_to_json(expected));
  CHECK(bonded_lpb(t, "matrix-matrix").bond_effective_modulus == 2.0 * bonded_lpb(base, "matrix-matrix").bond_effective_modulus);
  CHECK(bonded_lpb(t, "matrix-aggregate").bond_tensile_strength == 0.25 * bonded_lpb(base, "matrix-aggregate").bond_tensile_strength);

  // No keys: nothing scaled, κ left as the table has it (stiffness_ratio 0).
  CHECK(io::group_table_to_json(io::scaled_groups_from_json(base, Json::object(), "config.scaling")) ==
        io::group_table_to_json(base));
  // The compression program's default scaling is the identity too.
  const Json compression = io::read_config(data::compression_default_config_json, "");
  CHECK(io::group_table_to_json(io::scaled_groups_from_json(base, compression.at("scaling"), "config.scaling")) ==
        io::group_table_to_json(base));
}

TEST_CASE("calibration JSON: bad values are named by their full path") {
  const specimen::SpecimenGroups base = io::study_group_table();
  auto scaling_error = [&](const char* text) {
    return input_error_of([&] { (void)io::scaled_groups_from_json(base, Json::parse(text), "config.scaling"); });
  };
  CHECK(contains(scaling_error(R"({"modulus_factor": -1})"), "config.scaling.modulus_factor must be > 0"));
  CHECK(contains(scaling_error(R"({"strength_groups": ["matrix-matirx"]})"), "config.scaling.strength_groups"));
  CHECK(contains(scaling_error(R"({"strength_groups": ["matrix-matirx"]})"), "matrix-matirx"));
  CHECK(contains(scaling_error(R"({"modulus_groups": [3]})"), "config.scaling.modulus_groups must be an array of group names"));
  CHECK(contains(scaling_error(R"({"modulus_factr": 2})"), "config.scaling.modulus_factr"));

  auto stage_error = [&](const char* text) {
    return input_error_of([&] { (void)io::calibration_stage_from_json(Json::parse(text), "config.stage"); });
  };
  CHECK(contains(stage_error(R"({"modulus_groups": [], "strength_groups": [], "stiffness_ratio_groups": []})"),
                 "config.stage.fit_stiffness_ratio is missing"));
  CHECK(contains(stage_error(R"({"modulus_groups": [], "strength_groups": [], "stiffness_ratio_groups": [],
                                 "fit_stiffness_ratio": 1})"),
                 "config.stage.fit_stiffness_ratio must be"));

  Json chain = io::read_config(data::calibrate_chain_default_config_json, "");
  const lab::CalibrationChainParams p = io::calibration_chain_params_from_json(chain, false);
  CHECK(p.mortar.youngs_modulus == 24.0e9);  // the default config's values arrive
  CHECK(p.mortar_start.stiffness_ratio == 2.87);
  CHECK(p.concrete.fits_poisson() == false);  // no poisson_ratio key: ν not fitted
  chain["mortar_targets"]["max_iterations"] = 0;
  CHECK(contains(input_error_of([&] { (void)io::calibration_chain_params_from_json(chain, false); }),
                 "config.mortar_targets.max_iterations"));
  chain = io::read_config(data::calibrate_chain_default_config_json, "");
  chain["mortar_start"].erase("stiffness_ratio");
  CHECK(contains(input_error_of([&] { (void)io::calibration_chain_params_from_json(chain, false); }),
                 "config.mortar_start.stiffness_ratio is missing"));

  const Json calibrate = io::read_config(data::calibrate_default_config_json, "");
  const lab::CalibrationTargets t = io::params_from_json<lab::CalibrationTargets>(calibrate.at("targets"), "config.targets");
  CHECK(t.poisson_ratio == 0.18);
  CHECK(contains(input_error_of([&] {
                   (void)io::params_from_json<lab::CalibrationTargets>(Json::parse(R"({"ucs": 4e7, "poisson_ratio": 0.7})"),
                                                                       "config.targets");
                 }),
                 "config.targets.poisson_ratio"));
}
