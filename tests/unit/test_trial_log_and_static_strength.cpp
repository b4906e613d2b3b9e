// io/trial_log.hpp (the resumable log of the calibration chain) and lab/static_strength.hpp
// (where an SHPB test's f_cs comes from): memoisation, resume, refusals.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>

#include "sfrcdem/io/static_strength_json.hpp"
#include "sfrcdem/io/trial_log.hpp"
#include "support/approx.hpp"
#include "support/errors.hpp"

using namespace sfrcdem;
using sfrcdem::testing::contains;
using sfrcdem::testing::input_error_of;

namespace {
std::filesystem::path fresh_dir(const std::string& name) {
  const std::filesystem::path d = std::filesystem::temp_directory_path() / ("sfrcdem_" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}
}  // namespace

TEST_CASE("a trial log runs each (stage, key) once, and a resumed log skips the trials it has") {
  const auto file = fresh_dir("trial_log") / "trials.json";
  const io::Json identity = {{"config", 1}};
  int runs = 0;
  auto square = [&](double x) { return [&runs, x] { ++runs; return io::Json{{"y", x * x}}; }; };
  {
    io::TrialLog log(file, false, identity);
    CHECK(log.trial("a", {{"x", 2.0}}, square(2.0)).at("y") == 4.0);
    CHECK(log.trial("a", {{"x", 2.0}}, square(2.0)).at("y") == 4.0);  // memoised
    CHECK(log.trial("b", {{"x", 2.0}}, square(3.0)).at("y") == 9.0);  // another stage, another trial
    CHECK(runs == 2);
    CHECK(log.size() == 2);
  }
  {  // --resume: the file's trials are found; a new key still runs
    io::TrialLog log(file, true, identity);
    CHECK(log.size() == 2);
    CHECK(log.trial("a", {{"x", 2.0}}, square(5.0)).at("y") == 4.0);
    CHECK(log.trial("a", {{"x", 0.1 + 0.2}}, square(0.1 + 0.2)).at("y") == sfrcdem::testing::approx(0.09).epsilon(1e-12));
    CHECK(runs == 3);
  }
  {  // a double survives the file exactly, so the resumed key matches bit for bit
    io::TrialLog log(file, true, identity);
    CHECK(log.find("a", {{"x", 0.1 + 0.2}}) != nullptr);
    CHECK(log.find("a", {{"x", 0.3}}) == nullptr);
  }
  {  // without --resume the log starts empty
    io::TrialLog log(file, false, identity);
    CHECK(log.size() == 0);
  }
  // Another configuration must not reuse the log.
  { io::TrialLog log(file, false, identity); log.record("a", {{"x", 1.0}}, {{"y", 1.0}}); }
  CHECK(contains(input_error_of([&] { io::TrialLog(file, true, {{"config", 2}}); }), "another configuration"));
  std::ofstream(file) << "not json";
  CHECK(contains(input_error_of([&] { io::TrialLog(file, true, identity); }), "is not a trial log"));
}

TEST_CASE("the static strength of a DIF: a stated value needs its source, a results file must be of the same mix") {
  CHECK(contains(input_error_of([] { lab::given_static_strength(40e6, "", "config.static_strength"); }),
                 "config.static_strength.note"));
  CHECK(contains(input_error_of([] { lab::given_static_strength(-1.0, "lab", "config.static_strength"); }),
                 "config.static_strength.value_pa"));
  const lab::StaticStrength none;
  CHECK_FALSE(none.known());
  CHECK(lab::to_json(none).at("value_pa").is_null());

  specimen::SpecimenSpec spec;
  spec.seed = 11;
  spec.domain.diameter = 0.02, spec.domain.height = 0.01;
  spec.aggregate.volume_fraction = 0.0;
  spec.fiber.volume_fraction = 0.0;
  // The compression cylinder of a disc's mix: its diameter, twice as tall, same mix.
  const specimen::SpecimenSpec cyl = lab::compression_cylinder_of(spec, 2.0);
  CHECK(cyl.domain.diameter == spec.domain.diameter);
  CHECK(cyl.domain.height == sfrcdem::testing::approx(0.04).epsilon(1e-12));
  CHECK(lab::mix_of(cyl) == lab::mix_of(spec));

  const auto dir = fresh_dir("static_strength");
  auto write_results = [&](const specimen::SpecimenSpec& s, const char* groups) {
    const io::Json j = {{"ucs_pa", 42e6},
                        {"strain_at_peak", 0.002},
                        {"config", {{"specimen", specimen::to_json(s)}, {"specimen_file", ""}, {"groups", groups}}}};
    std::ofstream(dir / "results.json") << j.dump();
  };
  const specimen::SpecimenGroups calibrated = io::calibrated_group_table();
  write_results(cyl, "calibrated");
  const lab::StaticStrength f = io::static_strength_from_results(dir / "results.json", spec, calibrated, "p");
  CHECK(f.known());
  CHECK(f.value == 42e6);
  CHECK(f.source == "results_file");
  // Another group table, another seed, another matrix: refused.
  write_results(cyl, "study");
  CHECK(contains(input_error_of([&] { io::static_strength_from_results(dir / "results.json", spec, calibrated, "p"); }),
                 "another contact group table"));
  specimen::SpecimenSpec other = cyl;
  other.seed = 12;
  write_results(other, "calibrated");
  CHECK(contains(input_error_of([&] { io::static_strength_from_results(dir / "results.json", spec, calibrated, "p"); }),
                 "another mix"));
  other = cyl;
  other.matrix.target_porosity += 0.01;
  write_results(other, "calibrated");
  CHECK(contains(input_error_of([&] { io::static_strength_from_results(dir / "results.json", spec, calibrated, "p"); }),
                 "another mix"));
  CHECK(contains(input_error_of([&] { io::static_strength_from_results(dir / "none.json", spec, calibrated, "p"); }),
                 "cannot read"));
  // A file that is there but not JSON says so, not that it cannot be read.
  std::ofstream(dir / "broken.json") << "{\"ucs_pa\": 4";
  const std::string broken =
      input_error_of([&] { io::static_strength_from_results(dir / "broken.json", spec, calibrated, "p"); });
  CHECK(contains(broken, "broken.json is not JSON"));
  CHECK_FALSE(contains(broken, "cannot read"));
}

TEST_CASE("config.static_strength: every source's keys are read by path, none falls back silently") {
  specimen::SpecimenSpec spec;
  spec.domain.diameter = 0.02, spec.domain.height = 0.01;
  spec.aggregate.volume_fraction = 0.0, spec.fiber.volume_fraction = 0.0;
  const specimen::SpecimenGroups groups = io::calibrated_group_table();
  auto read = [&](const char* text) {
    return io::static_strength_from_json(io::Json::parse(text), "config.static_strength", spec, groups, {}, false);
  };
  // The sources that need no test run give their value (or none) and say where it came from.
  const lab::StaticStrength stated = read(R"({"source": "value", "value_pa": 41e6, "note": "lab cubes"})");
  CHECK(stated.value == 41e6);
  CHECK(stated.source == "value");
  CHECK(stated.note == "lab cubes");
  CHECK_FALSE(read(R"({"source": "none"})").known());
  // Each bad key is named by its full path.
  CHECK(contains(input_error_of([&] { read(R"({})"); }), "config.static_strength.source is missing"));
  CHECK(contains(input_error_of([&] { read(R"({"source": "guess"})"); }), "config.static_strength.source must be"));
  CHECK(contains(input_error_of([&] { read(R"({"source": "value", "value_pa": 41e6})"); }),
                 "config.static_strength.note is missing"));
  CHECK(contains(input_error_of([&] { read(R"({"source": "value", "value_pa": 41e6, "note": 3})"); }),
                 "config.static_strength.note must be a string"));
  CHECK(contains(input_error_of([&] { read(R"({"source": "none", "value_pa": 1})"); }),
                 "config.static_strength.value_pa is not a known key"));
  // A results_file that is not a string used to be ignored, and the test computed instead.
  CHECK(contains(input_error_of([&] { read(R"({"source": "compression", "results_file": 7})"); }),
                 "config.static_strength.results_file must be a string"));
  CHECK(contains(input_error_of([&] { read(R"({"source": "compression", "height_ratio": -2})"); }),
                 "config.static_strength.height_ratio"));
  CHECK(contains(input_error_of([&] { read(R"({"source": "compression", "test": {"local_damping": 2}})"); }),
                 "config.static_strength.test.local_damping"));
}
