// io/vtk_series.hpp: the VTK XML series of a running simulation, parsed back here: piece sizes and
// array names, displacement exactly 0 at frame 0 and exactly the motion after, the sign of the
// contact forces (compression positive), bonds and cracks, the .pvd listing complete frames only,
// a NaN frame refused with no file written, resume. The last case also writes the series that
// tests/examples/vtk_read_back.py reads with VTK itself (CTest unit/vtk_series/...).
#include <doctest/doctest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <sfrcdem/io/vtk_series.hpp>

#include "support/approx.hpp"
#include "support/errors.hpp"
#include "support/scenes.hpp"

using namespace sfrcdem;
using namespace sfrcdem::testing;
using contact::LinearParallelBond;

namespace {

using Laws = ContactLaws<contact::Linear, LinearParallelBond>;
using Sim = Simulation<Laws, integrator::VelocityVerlet>;

constexpr double r = 1e-3, dt = 1e-8, pull = 0.1;  // [m], [s], [m/s]
constexpr double overlap = 1e-6;                    // of the compressed pair [m]

/// Five balls (r = 1 mm): 0–1 bonded, 1 pulled away along +x at 0.1 m/s until the bond breaks
/// in tension; 2–3 held in a linear contact at 1 µm overlap (compression); 4 free, drifting.
Sim scene() {
  core::ParticleStore store;
  store.add_ball(ball({0, 0, 0}, r));
  store.add_ball(ball({2 * r, 0, 0}, r));
  store.add_ball(ball({0, 10e-3, 0}, r));
  store.add_ball(ball({2 * r - overlap, 10e-3, 0}, r));
  store.add_ball(ball({0, 20e-3, 0}, r, 2500.0, {0.05, -0.02, 0.01}));
  for (std::size_t i = 0; i < 4; ++i) store.set_fixed(i, true);
  store.set_velocity(1, {pull, 0, 0});
  contact::LinearParams linear;
  linear.effective_modulus = 10e9;
  linear.stiffness_ratio = 1.5;
  contact::LinearParallelBondParams bond;  // linear part off (docs/model.md §2.8 reference bond)
  bond.bond_effective_modulus = 30e9;
  bond.bond_stiffness_ratio = 2.0;
  bond.bond_tensile_strength = 5e6;
  bond.bond_cohesion = 10e6;
  bond.bond_friction_angle = 30.0;
  core::GroupTable<contact::Linear, LinearParallelBond> table({"matrix"});
  table.set_unbonded<contact::Linear>(0, 0, linear);
  table.set_bonded<LinearParallelBond>(0, 0, bond);
  Sim sim(std::move(store), table, {});
  const std::pair<std::uint32_t, std::uint32_t> pairs[] = {{0, 1}};
  sim.install_bonds(pairs);
  return sim;
}

/// Steps until the bond has broken, and 10 steps more.
void break_the_bond(Sim& sim) {
  for (int s = 0; s < 100000 && sim.bond_count() > 0; ++s) sim.step(dt);
  REQUIRE(sim.bond_count() == 0);
  for (int s = 0; s < 10; ++s) sim.step(dt);
}

const std::vector<std::int32_t> fibers = {-1, -1, 0, 0, -1};
const std::vector<io::VtkDisc> discs = {{{-5e-3, 0, 0}, {1, 0, 0}, 4e-3, "incident platen"},
                                        {{7e-3, 0, 0}, {-2, 0, 0}, 4e-3, "transmitted platen"}};

std::filesystem::path fresh_dir(const std::string& name) {
  const std::filesystem::path d = std::filesystem::temp_directory_path() / ("sfrcdem_" + name);
  std::filesystem::remove_all(d);
  return d;
}

std::string read(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// Every file of a folder with its contents.
std::map<std::string, std::string> snapshot(const std::filesystem::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(dir)) files[e.path().filename().string()] = read(e.path());
  return files;
}

/// A .vtp parsed the plain way: the Piece's counts and every named DataArray as numbers.
struct Vtp {
  std::map<std::string, long> counts;              // NumberOfPoints, NumberOfVerts, ...
  std::map<std::string, std::vector<double>> data;  // "Points" and the named arrays
  std::map<std::string, int> components;
  std::vector<std::string> point_arrays, cell_arrays;
};

std::string attribute(const std::string& element, const std::string& name) {
  const std::string key = " " + name + "=\"";
  const std::size_t at = element.find(key);
  if (at == std::string::npos) return "";
  const std::size_t begin = at + key.size();
  return element.substr(begin, element.find('"', begin) - begin);
}

Vtp parse(const std::filesystem::path& file) {
  const std::string s = read(file);
  REQUIRE_MESSAGE(!s.empty(), file.string());
  REQUIRE(s.find("</VTKFile>") != std::string::npos);
  Vtp v;
  const std::size_t piece = s.find("<Piece ");
  REQUIRE(piece != std::string::npos);
  const std::string head = s.substr(piece, s.find('>', piece) - piece);
  for (const char* k : {"NumberOfPoints", "NumberOfVerts", "NumberOfLines", "NumberOfStrips", "NumberOfPolys"})
    v.counts[k] = std::stol(attribute(head, k));
  const std::size_t point_data = s.find("<PointData>"), cell_data = s.find("<CellData>"), points = s.find("<Points>");
  for (std::size_t at = s.find("<DataArray"); at != std::string::npos; at = s.find("<DataArray", at + 1)) {
    const std::size_t open_end = s.find('>', at), close = s.find("</DataArray>", open_end);
    const std::string element = s.substr(at, open_end - at);
    std::string name = attribute(element, "Name");
    if (name == "connectivity" || name == "offsets") continue;
    if (at > points && name.empty()) name = "Points";
    const std::string comps = attribute(element, "NumberOfComponents");
    v.components[name] = comps.empty() ? 1 : std::stoi(comps);
    if (at > point_data && at < cell_data) v.point_arrays.push_back(name);
    if (at > cell_data && at < points) v.cell_arrays.push_back(name);
    std::vector<double>& values = v.data[name];
    const char* p = s.data() + open_end + 1;
    const char* end = s.data() + close;
    while (true) {
      char* next = nullptr;
      const double x = std::strtod(p, &next);
      if (next == p || next > end) break;
      values.push_back(x);
      p = next;
    }
  }
  return v;
}

Vec3 at3(const std::vector<double>& a, std::size_t i) { return {a[3 * i], a[3 * i + 1], a[3 * i + 2]}; }

/// Timesteps and files the .pvd lists.
std::vector<std::pair<double, std::string>> listed(const std::filesystem::path& pvd) {
  std::vector<std::pair<double, std::string>> out;
  const std::string s = read(pvd);
  for (std::size_t at = s.find("<DataSet"); at != std::string::npos; at = s.find("<DataSet", at + 1)) {
    const std::string element = s.substr(at, s.find("/>", at) - at);
    out.emplace_back(std::stod(attribute(element, "timestep")), attribute(element, "file"));
  }
  return out;
}

std::vector<Vec3> positions(const Sim& sim) {
  std::vector<Vec3> x;
  for (std::size_t i = 0; i < sim.particles().size(); ++i) x.push_back(sim.particles().position(i));
  return x;
}

}  // namespace

TEST_CASE("VTK series: two frames of a bonded pair that breaks and a compressed contact, read back") {
  const auto dir = fresh_dir("vtk_series_two_frames");
  io::VtkSeries series(dir, "run");
  CHECK(std::filesystem::is_directory(dir));
  Sim sim = scene();
  sim.step(dt);
  const std::vector<Vec3> x0 = positions(sim);
  const double t0 = sim.time();
  series.write_frame(sim, t0, fibers, discs);
  CHECK(series.frames() == 1);

  SUBCASE("frame 0: sizes, arrays, zero displacement, force signs") {
    const Vtp p = parse(series.frame_file(0, io::VtkPart::particles));
    CHECK(p.counts.at("NumberOfPoints") == 5);
    CHECK(p.counts.at("NumberOfVerts") == 5);
    CHECK(p.counts.at("NumberOfLines") + p.counts.at("NumberOfPolys") == 0);
    CHECK(p.point_arrays == std::vector<std::string>{"radius", "velocity", "displacement", "phase", "body", "fiber",
                                                     "broken_bonds"});
    CHECK(p.components.at("velocity") == 3);
    CHECK(p.components.at("displacement") == 3);
    for (std::size_t i = 0; i < 5; ++i) {
      CHECK(at3(p.data.at("Points"), i) == x0[i]);  // to_chars round-trips exactly
      CHECK(at3(p.data.at("displacement"), i) == Vec3::Zero());
      CHECK(at3(p.data.at("velocity"), i) == sim.particles().velocity(i));
      CHECK(p.data.at("radius")[i] == r);
      CHECK(p.data.at("fiber")[i] == fibers[i]);
      CHECK(p.data.at("body")[i] == -1);
      CHECK(p.data.at("broken_bonds")[i] == 0);
    }

    const Vtp c = parse(series.frame_file(0, io::VtkPart::contacts));
    REQUIRE(sim.contacts<contact::Linear>().size() == 1);
    REQUIRE(sim.contacts<LinearParallelBond>().size() == 1);
    CHECK(c.counts.at("NumberOfPoints") == 4);
    CHECK(c.counts.at("NumberOfLines") == 2);
    CHECK(c.cell_arrays == std::vector<std::string>{"normal_force", "shear_force", "force", "bonded", "group", "law"});
    // Law order: the linear contact (2–3) first, then the bond (0–1).
    CHECK(c.data.at("law") == std::vector<double>{0, 1});
    CHECK(c.data.at("bonded") == std::vector<double>{0, 1});
    CHECK(at3(c.data.at("Points"), 0) == x0[2]);
    CHECK(at3(c.data.at("Points"), 1) == x0[3]);
    const double fn_compressed = sim.contacts<contact::Linear>().state[0].normal_force;
    REQUIRE(fn_compressed > 0);
    CHECK(c.data.at("normal_force")[0] > 0);  // compression positive
    CHECK(c.data.at("normal_force")[0] == rel(fn_compressed));
    CHECK(std::abs(c.data.at("shear_force")[0]) < 1e-12 * fn_compressed);
    // The force on piece 2 (ball 3) points from 2 to 3 (+x): it is pushed away.
    CHECK(c.data.at("force")[0] == rel(fn_compressed));
    CHECK(c.data.at("normal_force")[1] < 0);  // the bond is pulled after one step: tension
    CHECK(c.data.at("group") == std::vector<double>{0, 0});

    const Vtp k = parse(series.frame_file(0, io::VtkPart::cracks));
    CHECK(k.counts.at("NumberOfPoints") == 0);
    CHECK(k.counts.at("NumberOfPolys") == 0);
    CHECK(k.cell_arrays == std::vector<std::string>{"normal", "radius", "group", "mode", "time"});

    const Vtp w = parse(series.frame_file(0, io::VtkPart::surfaces));
    CHECK(w.counts.at("NumberOfPoints") == 64);
    CHECK(w.counts.at("NumberOfPolys") == 2);
    CHECK(w.data.at("id") == std::vector<double>{0, 1});
    CHECK(at3(w.data.at("normal"), 1) == Vec3(-1, 0, 0));  // written unit
    for (std::size_t v = 0; v < 64; ++v) {
      const io::VtkDisc& d = discs[v / 32];
      const Vec3 q = at3(w.data.at("Points"), v);
      CHECK((q - d.centre).norm() == rel(d.radius));
      CHECK(std::abs((q - d.centre).dot(d.normal)) < 1e-15);
    }
    const std::string text = read(series.frame_file(0, io::VtkPart::surfaces));
    CHECK(contains(text, "<Array type=\"String\" Name=\"name\" NumberOfTuples=\"2\""));
    CHECK(contains(text, "105 110 99"));  // "inc"
  }

  SUBCASE("frame 1 after the break: displacement is the motion, one crack disc, the .pvd lists both") {
    break_the_bond(sim);
    const double t1 = sim.time();
    series.write_frame(sim, t1, fibers, discs);
    CHECK(series.frames() == 2);
    const Vtp p = parse(series.frame_file(1, io::VtkPart::particles));
    for (std::size_t i = 0; i < 5; ++i) {
      CAPTURE(i);
      const Vec3 moved = sim.particles().position(i) - x0[i];
      CHECK(at3(p.data.at("displacement"), i) == moved);
    }
    CHECK(at3(p.data.at("displacement"), 0) == Vec3::Zero());       // held
    CHECK(at3(p.data.at("displacement"), 1).x() > 3e-7);            // pulled past the break
    CHECK(at3(p.data.at("displacement"), 4).norm() > 0);            // drifting
    CHECK(p.data.at("broken_bonds") == std::vector<double>{1, 1, 0, 0, 0});

    const Vtp c = parse(series.frame_file(1, io::VtkPart::contacts));
    std::size_t contacts = 0;
    sim.visit_contact_lists([&]<class L>(const auto& list, const auto&) { contacts += list.size(); });
    CHECK(c.counts.at("NumberOfLines") == static_cast<long>(contacts));
    CHECK(c.counts.at("NumberOfPoints") == 2 * static_cast<long>(contacts));
    for (const double b : c.data.at("bonded")) CHECK(b == 0);
    CHECK(c.data.at("normal_force")[0] > 0);

    REQUIRE(sim.cracks().size() == 1);
    const observe::CrackEvent& e = sim.cracks().events()[0];
    const Vtp k = parse(series.frame_file(1, io::VtkPart::cracks));
    CHECK(k.counts.at("NumberOfPoints") == 16);
    CHECK(k.counts.at("NumberOfPolys") == 1);
    CHECK(k.data.at("mode") == std::vector<double>{static_cast<double>(contact::BreakMode::tension)});
    CHECK(k.data.at("time")[0] == e.time);
    CHECK(k.data.at("radius")[0] == e.radius);
    CHECK((at3(k.data.at("normal"), 0) - e.normal.normalized()).norm() < 1e-15);
    for (std::size_t v = 0; v < 16; ++v) {
      const Vec3 q = at3(k.data.at("Points"), v);
      CHECK((q - e.position).norm() == rel(e.radius));
      CHECK(std::abs((q - e.position).dot(e.normal)) < 1e-15);
    }

    const auto list = listed(series.pvd_path());
    REQUIRE(list.size() == 8);  // 2 frames × 4 parts
    std::vector<double> times;
    for (const auto& [t, file] : list) {
      if (times.empty() || times.back() != t) times.push_back(t);
      CHECK(std::filesystem::exists(dir / file));
    }
    CHECK(times == std::vector<double>{t0, t1});
    CHECK(list[0].second == "run_particles_0000.vtp");
    CHECK(list[7].second == "run_surfaces_0001.vtp");

    SUBCASE("a NaN velocity: SimulationError naming the particle, no file written or changed") {
      const auto before = snapshot(dir);
      sim.particles().set_velocity(3, {0, std::numeric_limits<double>::quiet_NaN(), 0});
      std::string message;
      try {
        series.write_frame(sim, t1 + dt, fibers, discs);
      } catch (const SimulationError& error) {
        message = error.what();
      }
      CHECK(contains(message, "particle 3: velocity is not finite"));
      CHECK(contains(message, "no file of the frame was written"));
      CHECK(series.frames() == 2);
      CHECK(snapshot(dir) == before);
      sim.particles().set_velocity(3, {0, 0, 0});
      sim.particles().set_position(2, {std::numeric_limits<double>::infinity(), 0, 0});
      CHECK_THROWS_AS(series.write_frame(sim, t1 + dt, fibers, discs), SimulationError);
      CHECK(snapshot(dir) == before);
    }

    SUBCASE("resume before frame 1: frame 0 kept, its positions the reference, frame 1 rewritten") {
      io::VtkSeries resumed(dir, "run");
      CHECK(resumed.resume(0.5 * (t0 + t1)) == 1);
      CHECK(listed(series.pvd_path()).size() == 4);
      for (int s = 0; s < 100; ++s) sim.step(dt);
      resumed.write_frame(sim, sim.time(), fibers, discs);
      CHECK(resumed.frames() == 2);
      const Vtp q = parse(resumed.frame_file(1, io::VtkPart::particles));
      for (std::size_t i = 0; i < 5; ++i) CHECK(at3(q.data.at("displacement"), i) == Vec3(sim.particles().position(i) - x0[i]));
      CHECK(listed(series.pvd_path()).back().first == sim.time());
      io::VtkSeries all(dir, "run");
      CHECK(all.resume(1.0) == 2);  // every frame is below 1 s
      io::VtkSeries none(dir, "run");
      CHECK(none.resume(t0) == 0);  // frame 0 is not below t0
      CHECK(listed(series.pvd_path()).empty());
    }
  }
  std::filesystem::remove_all(dir);
}

TEST_CASE("VTK series: refused input names what is wrong") {
  const auto dir = fresh_dir("vtk_series_refused");
  io::VtkSeries series(dir);
  Sim sim = scene();
  sim.step(dt);
  const std::vector<std::int32_t> short_fibers = {-1, -1};
  CHECK(contains(input_error_of([&] { series.write_frame(sim, 0.0, short_fibers); }), "fiber_of_particle has 2 entries for 5"));
  std::vector<io::VtkDisc> bad = discs;
  bad[1].normal = Vec3::Zero();
  CHECK(contains(input_error_of([&] { series.write_frame(sim, 0.0, fibers, bad); }), "surface 1 (transmitted platen)"));
  CHECK(!std::filesystem::exists(series.pvd_path()));
  series.write_frame(sim, sim.time());  // no fibres, no surfaces: 3 parts
  CHECK(listed(series.pvd_path()).size() == 3);
  CHECK(!std::filesystem::exists(series.frame_file(0, io::VtkPart::surfaces)));
  CHECK(parse(series.frame_file(0, io::VtkPart::particles)).data.at("fiber") == std::vector<double>(5, -1.0));
  CHECK(contains(input_error_of([&] { series.write_frame(sim, sim.time()); }), "frame time must be > the previous"));
  CHECK(contains(input_error_of([&] { io::VtkSeries("x", "a/b"); }), "stem must be a plain file name"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("VTK series: the series the Python check reads") {
  // Into $SFRCDEM_VTK_SERIES_DIR (the CTest fixture of tests/examples/vtk_read_back.py) or a
  // temporary folder; expected.json says what every listed file must hold, from the scene.
  const char* env = std::getenv("SFRCDEM_VTK_SERIES_DIR");
  const std::filesystem::path dir = env && *env ? std::filesystem::path(env) : fresh_dir("vtk_series_python");
  std::filesystem::remove_all(dir);
  io::VtkSeries series(dir, "series");
  Sim sim = scene();
  nlohmann::json frames = nlohmann::json::array();
  auto write = [&](bool with_surfaces) {
    const std::size_t n = sim.particles().size();
    std::size_t contacts = 0;
    sim.visit_contact_lists([&]<class L>(const auto& list, const auto&) { contacts += list.size(); });
    const std::size_t cracks = sim.cracks().size();
    nlohmann::json names = nlohmann::json::array();
    for (const io::VtkDisc& d : discs) names.push_back(d.name);
    nlohmann::json frame = {
        {"time", sim.time()},
        {"particles", {{"points", n}, {"verts", n}, {"lines", 0}, {"polys", 0}, {"broken_bonds_sum", 2 * cracks}}},
        {"contacts", {{"points", 2 * contacts}, {"verts", 0}, {"lines", contacts}, {"polys", 0}}},
        {"cracks", {{"points", 16 * cracks}, {"verts", 0}, {"lines", 0}, {"polys", cracks}}}};
    if (with_surfaces)
      frame["surfaces"] = {{"points", 32 * discs.size()}, {"verts", 0}, {"lines", 0}, {"polys", discs.size()}, {"names", names}};
    series.write_frame(sim, sim.time(), fibers, with_surfaces ? std::span<const io::VtkDisc>(discs) : std::span<const io::VtkDisc>());
    frames.push_back(frame);
  };
  sim.step(dt);
  write(true);
  for (int s = 0; s < 200; ++s) sim.step(dt);
  write(false);  // a frame without surfaces
  break_the_bond(sim);
  write(true);
  REQUIRE(series.frames() == 3);
  const nlohmann::json expected = {
      {"pvd", series.pvd_path().filename().string()},
      {"frames", frames},
      {"point_arrays", {{"particles", {{"radius", 1}, {"velocity", 3}, {"displacement", 3}, {"phase", 1}, {"body", 1},
                                       {"fiber", 1}, {"broken_bonds", 1}}}}},
      {"cell_arrays", {{"contacts", {{"normal_force", 1}, {"shear_force", 1}, {"force", 3}, {"bonded", 1}, {"group", 1}, {"law", 1}}},
                       {"cracks", {{"normal", 3}, {"radius", 1}, {"group", 1}, {"mode", 1}, {"time", 1}}},
                       {"surfaces", {{"normal", 3}, {"id", 1}, {"radius", 1}}}}}};
  io::write_file_atomically(dir / "expected.json", expected.dump(2) + "\n");
  CHECK(listed(series.pvd_path()).size() == 11);  // 4 + 3 + 4
  if (!(env && *env)) std::filesystem::remove_all(dir);
}
