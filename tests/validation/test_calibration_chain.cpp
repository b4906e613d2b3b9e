// The calibration chain (lab/calibration_chain.hpp) end to end on small specimens, from the
// study's table as printed: every stage reaches its targets within tolerance, the pull-out is a
// pull-out (peak below the fibre's rupture load), and a resumed chain retraces it bit for bit
// from its log. Label `validation` (about ten minutes on one core).
#include <doctest/doctest.h>

#include <filesystem>

#include "sfrcdem/lab/calibration_chain.hpp"
#include "sfrcdem/specimen/builder.hpp"
#include "support/approx.hpp"

using namespace sfrcdem;

namespace {
specimen::Specimen build(const char* json) {
  return specimen::build_specimen(specimen::spec_from_json(io::Json::parse(json)));
}
}  // namespace

TEST_CASE("the calibration chain reaches every stage's targets from the printed table, and resumes from its log") {
  const specimen::Specimen mortar = build(R"({"seed": 5, "domain": {"shape": "cylinder", "diameter": 0.010, "height": 0.020},
      "aggregate": {"volume_fraction": 0.0}, "fiber": {"volume_fraction": 0.0},
      "matrix": {"min_radius": 0.00045, "max_radius": 0.00072, "target_porosity": 0.41}})");
  const char* concrete_spec = R"({"seed": 6, "domain": {"shape": "cylinder", "diameter": 0.012, "height": 0.024},
      "aggregate": {"volume_fraction": 0.25, "sieve_curve": [[0.0024, 0.0], [0.0036, 100.0]]},
      "fiber": {"volume_fraction": FIBRES, "ball_radius": 0.0004, "balls_per_fiber": 8},
      "matrix": {"min_radius": 0.00045, "max_radius": 0.00072, "target_porosity": 0.47}})";
  auto with_fibres = [&](const char* f) {
    std::string s = concrete_spec;
    s.replace(s.find("FIBRES"), 6, f);
    return build(s.c_str());
  };
  const specimen::Specimen concrete = with_fibres("0.0"), check = with_fibres("0.01");

  lab::CalibrationChainParams p;
  p.mortar.poisson_ratio = 0.18;  // what a 10 mm mortar reaches with κ ≤ 3 (docs/lab.md §5)
  p.mortar_start = {1.2, 0.12, 2.4};
  p.test.platen_speed = 0.125;
  p.test.max_axial_strain = 0.01;
  const specimen::SpecimenGroups printed = io::study_group_table();

  const auto dir = std::filesystem::temp_directory_path() / "sfrcdem_chain_validation";
  std::filesystem::remove_all(dir);
  io::TrialLog log(dir / "trials.json", false, {{"test", "chain"}});
  const lab::CalibrationChainResult r = lab::calibration_chain(printed, {mortar, concrete, check}, p, log);
  const io::Json& rep = r.report;
  MESSAGE(rep.dump(1));
  CHECK(r.converged);
  CHECK(rep.at("fiber_tension").at("within_tolerance").get<bool>());
  CHECK(rep.at("mortar").at("converged").get<bool>());
  CHECK(rep.at("concrete").at("converged").get<bool>());
  CHECK(rep.at("pullout").at("within_tolerance").get<bool>());
  CHECK(rep.at("pullout").at("pulled_out").get<bool>());
  CHECK(rep.at("pullout").at("peak_load_n").get<double>() < rep.at("pullout").at("fiber_rupture_load_n").get<double>());
  // The last mortar and concrete measurements are within their targets, checked here from the numbers.
  const io::Json& m = rep.at("mortar").at("trials").back().at("result");
  CHECK(std::abs(m.at("youngs_modulus_pa").get<double>() / p.mortar.youngs_modulus - 1) <= p.mortar.modulus_tolerance);
  CHECK(std::abs(m.at("ucs_pa").get<double>() / p.mortar.ucs - 1) <= p.mortar.ucs_tolerance);
  CHECK(std::abs(m.at("poisson_ratio").get<double>() - p.mortar.poisson_ratio) <= p.mortar.poisson_tolerance);
  const io::Json& c = rep.at("concrete").at("trials").back().at("result");
  CHECK(std::abs(c.at("youngs_modulus_pa").get<double>() / p.concrete.youngs_modulus - 1) <= p.concrete.modulus_tolerance);
  CHECK(std::abs(c.at("ucs_pa").get<double>() / p.concrete.ucs - 1) <= p.concrete.ucs_tolerance);
  // The calibrated table is a bonded-particle model of a weak geomaterial now, not of a rock:
  // its matrix bond strength is of the order of the UCS (PC2004: UCS ≈ 1.1–1.5 σ̄c).
  const double sigma_c = lab::group_bond_params(r.table, lab::kMatrixGroup).bond_tensile_strength;
  CHECK(sigma_c > p.mortar.ucs / 3);
  CHECK(sigma_c < p.mortar.ucs * 1.5);

  // Resumed from the log: no trial runs again (the callback would see it), same table, same report.
  io::TrialLog resumed(dir / "trials.json", true, {{"test", "chain"}});
  int reruns = 0;
  const lab::CalibrationChainResult again = lab::calibration_chain(
      printed, {mortar, concrete, check}, p, resumed,
      [&](const std::string&, const io::Json&, const lab::UniaxialCompressionResult&) { ++reruns; });
  CHECK(reruns == 0);
  CHECK(io::group_table_to_json(again.table) == io::group_table_to_json(r.table));
  CHECK(again.report == r.report);
}
