// The fuzz corpus and regressions, replayed in the default suite (docs/reliability.md, "Fuzzing"):
// every file of tests/fuzz/corpus/<target>/ and tests/fuzz/regressions/<target>/ goes through its
// fuzz target (tests/fuzz/targets.hpp, the code the libFuzzer programs run) and must be accepted
// or refused with a documented exception (InputError, SimulationError) with a message; and the
// errors of the config readers name the full JSON path a user looks for in the file.
#include <doctest/doctest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "fuzz/targets.hpp"
#include "support/errors.hpp"

using namespace sfrcdem;
using namespace sfrcdem::testing;

namespace {

const std::filesystem::path kFuzzDir = std::filesystem::path(__FILE__).parent_path().parent_path() / "fuzz";

std::vector<std::filesystem::path> files_in(const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> out;
  if (std::filesystem::is_directory(dir))
    for (const auto& e : std::filesystem::directory_iterator(dir))
      if (e.is_regular_file() && e.path().filename().string()[0] != '.') out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

std::string read_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// The InputError of the shpb program's config reader on `text` ("" if accepted).
std::string shpb_config_error(const std::string& text) {
  const std::filesystem::path file = fuzz::scratch() / "replay_shpb_config.json";
  fuzz::write_bytes(file, text);
  return input_error_of([&] { fuzz::read_shpb_config(file); });
}

}  // namespace

TEST_CASE("fuzz replay: every corpus and regression input is accepted or refused with a documented error") {
  std::size_t total = 0;
  for (const fuzz::Target& t : fuzz::all_targets()) {
    const std::string name(t.name);
    const auto seeds = files_in(kFuzzDir / "corpus" / name);
    const auto regressions = files_in(kFuzzDir / "regressions" / name);
    CAPTURE(name);
    CHECK_MESSAGE(!seeds.empty(), "no seed corpus for target " << name);
    std::size_t accepted = 0, rejected = 0, skipped = 0;
    for (const auto* list : {&seeds, &regressions})
      for (const std::filesystem::path& f : *list) {
        const std::string file = f.string();
        CAPTURE(file);
        fuzz::Outcome o = fuzz::Outcome::skipped;
        CHECK_NOTHROW(o = t.run(read_bytes(f)));
        (o == fuzz::Outcome::accepted ? accepted : o == fuzz::Outcome::rejected ? rejected : skipped) += 1;
        ++total;
      }
    // The generated seeds (gen_*, tests/fuzz/make_seeds.cpp) are valid inputs: they load, so the
    // targets reach the parsers behind the first checks. (The copies of the example configs may
    // name files that are not there; the regressions are mostly refused inputs.)
    for (const std::filesystem::path& f : seeds)
      if (f.filename().string().rfind("gen_", 0) == 0) {
        const std::string seed = f.string();
        CAPTURE(seed);
        CHECK(t.run(read_bytes(f)) == fuzz::Outcome::accepted);
      }
    MESSAGE(name << ": " << seeds.size() << " seeds, " << regressions.size() << " regressions: " << accepted
                 << " accepted, " << rejected << " refused, " << skipped << " not JSON");
  }
  CHECK(total > 30);
}

TEST_CASE("fuzz replay: the targets accept the valid states they are made from") {
  const specimen::Specimen s = fuzz::tiny_specimen();
  CHECK(fuzz::specimen_state(specimen::specimen_state_bytes(s)) == fuzz::Outcome::accepted);
  CHECK(fuzz::specimen_file(specimen::specimen_metadata(s, "specimen_file_valid.bin").dump()) == fuzz::Outcome::accepted);
  CHECK(fuzz::specimen_spec(specimen::to_json(s.spec).dump()) == fuzz::Outcome::accepted);
  CHECK(fuzz::sealed_file(io::seal(io::kSpecimenState, "x")) == fuzz::Outcome::accepted);
  CHECK(fuzz::sealed_file("not sealed") == fuzz::Outcome::rejected);
  CHECK(fuzz::specimen_spec("not JSON") == fuzz::Outcome::skipped);
}

TEST_CASE("config errors name the full JSON path, as the user's file has it") {
  SUBCASE("specimen: config.specimen.domain.diameter in an SHPB config, the spec's own path alone") {
    CHECK(contains(shpb_config_error(R"({"specimen": {"domain": {"diameter": -1}}})"),
                   "config.specimen.domain.diameter must be > 0, got -1"));
    CHECK(contains(shpb_config_error(R"({"specimen": {"fiber": {"ball_radius": "big"}}})"),
                   "config.specimen.fiber.ball_radius must be a number"));
    CHECK(contains(shpb_config_error(R"({"specimen": {"matrix": {"porsity": 0.4}}})"),
                   "config.specimen.matrix.porsity is not a known key"));
    const std::string e = input_error_of([] {
      (void)specimen::spec_from_json(io::Json::parse(R"({"domain": {"diameter": -1}})"), "config.specimen");
    });
    CHECK(contains(e, "config.specimen.domain.diameter must be > 0"));
    // Without a path (the spec is the whole document) the keys are named from the top.
    CHECK(contains(input_error_of([] { (void)specimen::spec_from_json(io::Json::parse(R"({"domain": {"height": 0}})")); }),
                   "domain.height must be > 0"));
  }
  SUBCASE("group table: config.groups.groups[k]...") {
    CHECK(contains(shpb_config_error(R"({"groups": {"phases": ["matrix"], "groups": [{"phases": ["matrix", "matrix"],
                     "unbonded": {"law": "linear", "params": {"friction": -1}}}]}})"),
                   "config.groups.groups[0].unbonded.params.friction must be >= 0"));
    CHECK(contains(shpb_config_error(R"({"groups": {"phases": ["matrix", "fibre"], "groups": [{"phases": ["matrix", "fiber"],
                     "unbonded": {"law": "linear", "params": {}}}]}})"),
                   "config.groups.groups[0].phases[1]: 'fiber' is not a declared phase"));
    CHECK(contains(input_error_of([] { (void)io::study_or_group_table(io::Json::parse(R"({"phases": 3, "groups": []})"), "config.groups"); }),
                   "config.groups.phases must be a non-empty array"));
  }
  SUBCASE("lab test: config.test...") {
    CHECK(contains(input_error_of([] {
                     (void)io::uniaxial_params_from_json(io::Json::parse(R"({"platen_contact": {"friction": -1}})"), "config.test");
                   }),
                   "config.test.platen_contact.friction must be >= 0"));
    CHECK(contains(input_error_of([] {
                     (void)io::params_from_json<lab::FiberTensionParams>(io::Json::parse(R"({"ball_count": 4294967326})"),
                                                                         "config.fiber_tension");
                   }),
                   "config.fiber_tension.ball_count must be an integer in ["));  // not wrapped around to 30
    CHECK(contains(input_error_of([] {
                     (void)io::params_from_json<lab::PullOutParams>(io::Json::parse(R"({"fiber_ball_radius": "0.5 mm"})"),
                                                                    "config.pullout");
                   }),
                   "config.pullout.fiber_ball_radius must be a number"));
  }
  SUBCASE("SHPB: config.incident_bar..., config.source...") {
    CHECK(contains(shpb_config_error(R"({"incident_bar": {"length_m": -1.0}})"), "config.incident_bar.length_m must be > 0"));
    CHECK(contains(shpb_config_error(R"({"source": {"kind": "half_sine", "amplitude": 0.001}})"),
                   "config.source.duration_s is missing"));
    CHECK(contains(shpb_config_error(R"({"static_strength": {"source": "value", "value_pa": 4e7}})"),
                   "config.static_strength.note is missing"));
  }
}
