// Sealed binary files (io/sealed_file.hpp): a checkpoint or a saved specimen state with any one
// byte changed, truncated, extended, of another kind or of another format version is refused
// with a message naming the file and the fault, before any state is touched; the file as
// written loads.
#include <doctest/doctest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>

#include "sfrcdem/io/checkpoint.hpp"
#include "sfrcdem/io/sealed_file.hpp"
#include "sfrcdem/specimen/builder.hpp"
#include "support/errors.hpp"
#include "support/scenes.hpp"

using namespace sfrcdem;
using namespace sfrcdem::testing;

namespace {

std::string read_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
void write_bytes(const std::filesystem::path& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

using Sim = Simulation<LinearOnly, integrator::VelocityVerlet>;

/// Four balls that have moved and touched: a small but non-trivial checkpoint.
Sim small_scene() {
  core::ParticleStore store;
  for (int k = 0; k < 4; ++k) store.add_ball(ball({k * 2.01e-3, 0, 0}, 1e-3, 2500.0, Vec3(k % 2 ? -0.3 : 0.3, 0, 0)));
  contact::LinearParams p;
  p.normal_stiffness = 1e5;
  p.shear_stiffness = 5e4;
  p.friction = 0.3;
  Sim sim(std::move(store), linear_table(p), {});
  for (int s = 0; s < 200; ++s) sim.step(1e-7);
  return sim;
}

bool same_particles(const Sim& a, const Sim& b) {
  const auto& p = a.particles();
  const auto& q = b.particles();
  if (p.size() != q.size()) return false;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.x[i] != q.x[i] || p.vx[i] != q.vx[i] || p.fx[i] != q.fx[i]) return false;
  return a.step_count() == b.step_count() && a.time() == b.time();
}

}  // namespace

TEST_CASE("sealed file: header fields and checksum, and every fault named") {
  const std::string payload = "some payload bytes";
  const std::string sealed = io::seal(io::kSimulationCheckpoint, payload);
  CHECK(sealed.size() == payload.size() + 32 + io::kSimulationCheckpoint.name.size());
  CHECK(io::unseal(io::kSimulationCheckpoint, sealed, "f") == payload);
  auto error = [&](const std::string& bytes, const io::SealedKind& kind = io::kSimulationCheckpoint) {
    return input_error_of([&] { (void)io::unseal(kind, bytes, "dir/file.bin"); });
  };
  CHECK(contains(error(sealed, io::kSpecimenState), "specimen state dir/file.bin: is a simulation checkpoint file"));
  CHECK(contains(error(sealed.substr(0, sealed.size() - 1)), "truncated: 17 payload bytes, the header says 18"));
  CHECK(contains(error(sealed + "x"), "has extra bytes"));
  CHECK(contains(error("not a sealed file at all"), "not an sfrcdem file"));
  CHECK(contains(error(""), "not an sfrcdem file"));
  std::string corrupt = sealed;
  corrupt.back() ^= 0x01;
  CHECK(contains(error(corrupt), "checksum mismatch"));
  const io::SealedKind newer{io::kSimulationCheckpoint.name, io::kSimulationCheckpoint.version + 1};
  CHECK(contains(error(io::seal(newer, payload)), "format version 2, this build reads version 1"));
  // The checksum is XXH3-64 of the payload: a published test vector (xxHash's own: the empty input).
  CHECK(io::checksum64("") == 0x2D06800538D394C2ull);
}

TEST_CASE("a checkpoint with any one byte changed is refused before the state is touched") {
  const std::filesystem::path file = std::filesystem::temp_directory_path() / "sfrcdem_test_sealed_checkpoint.bin";
  const Sim saved = small_scene();
  io::save_checkpoint(saved, file);
  const std::string good = read_bytes(file);
  REQUIRE(good.size() > 500);
  {
    Sim loaded = small_scene();
    for (int s = 0; s < 50; ++s) loaded.step(1e-7);  // a different state, then the file's
    io::load_checkpoint(loaded, file);
    CHECK(same_particles(loaded, saved));
  }
  const Sim untouched = small_scene();
  Sim target = small_scene();
  std::size_t refused = 0;
  for (std::size_t at = 0; at < good.size(); ++at) {  // every position, one bit each
    std::string bad = good;
    bad[at] = static_cast<char>(bad[at] ^ (1 << (at % 8)));
    write_bytes(file, bad);
    const std::string what = input_error_of([&] { io::load_checkpoint(target, file); });
    refused += !what.empty() && contains(what, file.string());
  }
  CHECK(refused == good.size());
  CHECK(same_particles(target, untouched));  // no refused file changed the simulation
  // Truncated anywhere.
  for (std::size_t keep : {std::size_t{0}, std::size_t{7}, std::size_t{30}, good.size() / 2, good.size() - 1}) {
    write_bytes(file, good.substr(0, keep));
    CHECK_FALSE(input_error_of([&] { io::load_checkpoint(target, file); }).empty());
  }
  CHECK(same_particles(target, untouched));
  std::filesystem::remove(file);
}

TEST_CASE("a saved specimen state with a changed byte is refused; the saved one reloads bit for bit") {
  const specimen::Specimen s = specimen::build_specimen(specimen::spec_from_json(io::Json::parse(R"({
    "seed": 5,
    "domain": {"shape": "box", "size": [0.006, 0.006, 0.008]},
    "aggregate": {"volume_fraction": 0.0},
    "fiber": {"volume_fraction": 0.0},
    "matrix": {"target_porosity": 0.42}
  })")));
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "sfrcdem_test_sealed_specimen";
  std::filesystem::create_directories(dir);
  const std::filesystem::path json = dir / "specimen.json", bin = dir / "specimen.bin";
  specimen::save_specimen(s, json);
  const std::string good = read_bytes(bin);
  REQUIRE(good.size() > 10000);
  const specimen::Specimen back = specimen::load_specimen(json);
  CHECK(specimen::specimen_state_bytes(back) == specimen::specimen_state_bytes(s));
  // 1000 random positions (seeded), one bit each; plus every byte of the header.
  std::mt19937_64 rng(2026);
  std::size_t tried = 0, refused = 0;
  auto flip_at = [&](std::size_t at) {
    std::string bad = good;
    bad[at] = static_cast<char>(bad[at] ^ (1 << (rng() % 8)));
    write_bytes(bin, bad);
    const std::string what = input_error_of([&] { (void)specimen::load_specimen(json); });
    ++tried;
    refused += contains(what, bin.string());
  };
  for (std::size_t at = 0; at < 64; ++at) flip_at(at);
  for (int k = 0; k < 1000; ++k) flip_at(rng() % good.size());
  CHECK(refused == tried);
  write_bytes(bin, good);
  CHECK(specimen::specimen_state_bytes(specimen::load_specimen(json)) == specimen::specimen_state_bytes(s));
  std::filesystem::remove_all(dir);
}
