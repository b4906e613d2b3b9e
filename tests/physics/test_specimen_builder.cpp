// The SFRC specimen builder on one small specimen (16 mm × 24 mm, 25 % aggregates, 2 % fibres,
// about 2000 matrix balls; built once, a few seconds in Release): volume fractions and porosity
// on target, equilibrium, no aggregate–aggregate overlap, no fibre or matrix ball inside an
// aggregate, ball overlaps below the stated tolerance, flexible fibres, Table 1 laws on every
// contact of the ready simulation, save/load bit for bit, VTK output, runtime errors.
#include <doctest/doctest.h>

#include "support/approx.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <filesystem>
#include <fstream>
#include <cstring>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include "sfrcdem/integrator/central_difference.hpp"
#include "sfrcdem/specimen/builder.hpp"

using namespace sfrcdem;
using namespace sfrcdem::specimen;
using io::Json;

namespace {

SpecimenSpec small_spec() {
  return spec_from_json(Json::parse(R"({
    "seed": 11,
    "domain": {"shape": "cylinder", "diameter": 0.016, "height": 0.024},
    "aggregate": {"volume_fraction": 0.25, "sieve_curve": [[0.003, 0], [0.005, 100]]},
    "fiber": {"volume_fraction": 0.02, "balls_per_fiber": 10, "ball_radius": 0.0004, "placement": "after_aggregates"},
    "matrix": {"target_porosity": 0.49}
  })"));
}

const Specimen& built() {
  static const Specimen s = build_specimen(small_spec());
  return s;
}

std::filesystem::path scratch_dir(const std::string& name) {
  const std::filesystem::path p = std::filesystem::temp_directory_path() / ("sfrcdem_test_" + name);
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

}  // namespace

// One test case (CTest runs each case in its own process, so the specimen is built once per
// process): the checks are its subcases.
TEST_CASE("builder: the small SFRC specimen") {
  SUBCASE("volume fractions within 0.2 points of the target, porosity within 0.01") {
    const SpecimenReport& r = built().report;
    MESSAGE("aggregate " << r.aggregate_volume_fraction.achieved << ", fibre " << r.fiber_volume_fraction.achieved
                         << ", porosity " << r.matrix_porosity.achieved << ", particles " << r.particle_count
                         << ", build " << r.build_time_s << " s");
    CHECK(std::abs(r.aggregate_volume_fraction.achieved - 0.25) <= 0.002);
    CHECK(std::abs(r.fiber_volume_fraction.achieved - 0.02) <= 0.002);
    CHECK(std::abs(r.matrix_porosity.achieved - 0.49) <= 0.01 + 1e-12);
    // The report's fractions agree with the particles themselves.
    const Specimen& s = built();
    double v_fiber = 0.0, v_matrix = 0.0, v_agg = 0.0;
    for (std::size_t i = 0; i < s.particles.size(); ++i) {
      const double v = 4.0 / 3.0 * std::numbers::pi * std::pow(s.particles.radius[i], 3);
      if (s.particles.phase[i] == kFiberPhase) v_fiber += v;
      if (s.particles.phase[i] == kMatrixPhase) v_matrix += v;
    }
    for (std::size_t b = 0; b < s.particles.clumps.size(); ++b) v_agg += s.particles.clumps.real_mass[b] / s.spec.aggregate.density;
    const double V = s.spec.domain.volume();
    CHECK(v_fiber / V == sfrcdem::testing::approx(r.fiber_volume_fraction.achieved).epsilon(1e-9));
    CHECK(v_agg / V == sfrcdem::testing::approx(r.aggregate_volume_fraction.achieved).epsilon(1e-9));
    CHECK(1.0 - v_matrix / (V - v_agg - v_fiber) == sfrcdem::testing::approx(r.matrix_porosity.achieved).epsilon(1e-9));
  }

  SUBCASE("matrix balls stored along a space-filling curve: array neighbours are space neighbours") {
    // The packer places them in random order; the builder sorts them by Morton cell (edge 2·r_max)
    // so a contact's two balls sit close in the particle arrays. Random order would put
    // consecutive balls about half the specimen apart.
    const Specimen& s = built();
    const std::size_t first = s.matrix_begin(), n = s.particles.size() - first;
    REQUIRE(n > 1000);
    double step = 0.0, spread = 0.0;
    Vec3 centroid = Vec3::Zero();
    for (std::size_t i = first; i < s.particles.size(); ++i) centroid += s.particles.position(i) / static_cast<double>(n);
    for (std::size_t i = first; i < s.particles.size(); ++i) {
      spread += (s.particles.position(i) - centroid).norm() / static_cast<double>(n);
      if (i > first) step += (s.particles.position(i) - s.particles.position(i - 1)).norm() / static_cast<double>(n - 1);
    }
    const double cell = 2.0 * s.spec.matrix.max_radius;
    MESSAGE("mean step between consecutive matrix balls " << step << " m, cell " << cell << " m, spread " << spread << " m");
    CHECK(step < 2.0 * cell);
    CHECK(step < 0.3 * spread);  // two random balls: about 1.2 spreads apart
  }

  SUBCASE("equilibrated, with a small locked-in stress") {
    const SpecimenReport& r = built().report;
    MESSAGE("ratio " << r.unbalanced_force_ratio << " after " << r.equilibration_steps << " steps, mean stress "
                     << r.mean_stress << " Pa, radius scale " << r.radius_scale);
    CHECK(r.equilibrium_reached);
    CHECK(r.unbalanced_force_ratio < 1e-4);
    CHECK(r.mean_stress > 0.0);
    CHECK(r.mean_stress < 30e6);
  }

  SUBCASE("no aggregate overlaps another; no fibre or matrix ball inside an aggregate") {
    const Specimen& s = built();
    const std::vector<Polyhedron> polys = aggregate_polyhedra(s);
    REQUIRE(polys.size() == s.aggregates.size());
    REQUIRE(!polys.empty());
    // Exact separating-axis test, and independently: no vertex of one inside the other.
    std::size_t near_pairs = 0;
    for (std::size_t a = 0; a < polys.size(); ++a)
      for (std::size_t b = a + 1; b < polys.size(); ++b) {
        const auto sa = builder_detail::convex_shape(polys[a]), sb = builder_detail::convex_shape(polys[b]);
        if ((sa.center - sb.center).norm() > sa.bounding_radius + sb.bounding_radius) continue;
        ++near_pairs;
        CHECK(builder_detail::separation(sa, sb) > 0.0);
        for (const Vec3& v : polys[a].vertices()) CHECK_FALSE(polys[b].contains(v));
        for (const Vec3& v : polys[b].vertices()) CHECK_FALSE(polys[a].contains(v));
      }
    MESSAGE(near_pairs << " aggregate pairs within bounding-sphere reach");
    // Fibre and matrix balls: centre outside every polyhedron, by at least half a radius. (The pebble
    // union, not the polyhedron, is the DEM body: where it leaves a scallop under a face or does not
    // reach into a corner, a ball's surface can dip below the face by the scallop's depth.)
    double worst_fiber = 1e9, worst_matrix = 1e9;
    for (std::size_t i = s.fiber_begin(); i < s.particles.size(); ++i) {
      const Vec3 c = s.particles.position(i);
      const double r = s.particles.radius[i];
      for (const Polyhedron& p : polys) {
        if ((c - p.centroid()).norm() > r + p.bounding_box().sizes().norm()) continue;
        const double d = p.signed_distance(c) / r;
        if (s.particles.phase[i] == kFiberPhase) worst_fiber = std::min(worst_fiber, d);
        else worst_matrix = std::min(worst_matrix, d);
      }
    }
    MESSAGE("least distance centre–polyhedron / r: fibre balls " << worst_fiber << ", matrix balls " << worst_matrix);
    CHECK(worst_fiber > 0.5);
    CHECK(worst_matrix > 0.5);
    CHECK(s.report.fiber_balls_inside_aggregates == 0);
    CHECK(s.report.matrix_balls_inside_aggregates == 0);
    CHECK(s.report.aggregate_overlaps == 0);
  }

  SUBCASE("overlaps between balls stay below the stated tolerance") {
    const Specimen& s = built();
    const core::ParticleStore& p = s.particles;
    const double tol = s.spec.equilibration.overlap_tolerance;
    double worst = 0.0;
    // Brute force over the balls (not the pebbles), independent of the builder's grids.
    for (std::size_t i = s.fiber_begin(); i < p.size(); ++i)
      for (std::size_t j = i + 1; j < p.size(); ++j) {
        if (s.fiber[i] >= 0 && s.fiber[i] == s.fiber[j]) continue;  // a fibre's own links touch exactly
        const double ov = p.radius[i] + p.radius[j] - (p.position(i) - p.position(j)).norm();
        worst = std::max(worst, ov / std::min(p.radius[i], p.radius[j]));
      }
    MESSAGE("max ball overlap " << worst << " of the smaller radius (tolerance " << tol << "), with pebbles "
                                << s.report.max_pebble_overlap_ratio);
    CHECK(worst < tol);
    CHECK(worst == sfrcdem::testing::approx(s.report.max_overlap_ratio).epsilon(1e-9));
    CHECK(s.report.max_pebble_overlap_ratio < 2 * tol);
  }

  SUBCASE("labels, flexible fibres and bonds") {
    const Specimen& s = built();
    const core::ParticleStore& p = s.particles;
    REQUIRE(s.body.size() == p.size());
    REQUIRE(s.fiber.size() == p.size());
    // Aggregates are rigid clumps; fibres and matrix balls are free balls.
    CHECK(p.clumps.size() == s.aggregates.size());
    std::set<std::int32_t> matrix_bodies;
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (p.phase[i] == kAggregatePhase) {
        CHECK(p.fixed[i] == core::kPebble);
      } else {
        CHECK(p.fixed[i] == core::kFree);
        CHECK(p.body[i] == core::kNoBody);
      }
      if (p.phase[i] == kMatrixPhase) CHECK(matrix_bodies.insert(s.body[i]).second);  // each its own body
    }
    CHECK(matrix_bodies.size() == s.report.phases[0].bodies);
    // Every fibre link is bonded; every bond joins a bonded group of Table 1.
    std::set<std::pair<std::uint32_t, std::uint32_t>> bonds;
    for (const BondPair& b : s.bonds) {
      CHECK(b.a < b.b);
      bonds.insert({b.a, b.b});
      const bool fiber_link = s.fiber[b.a] >= 0 && s.fiber[b.a] == s.fiber[b.b] && b.b == b.a + 1;
      const bool with_matrix = p.phase[b.a] == kMatrixPhase || p.phase[b.b] == kMatrixPhase;
      CHECK((fiber_link || with_matrix));
    }
    CHECK(bonds.size() == s.bonds.size());
    std::size_t links = 0;
    for (const FiberRecord& f : s.fibers)
      for (std::uint32_t k = 0; k + 1 < f.count; ++k, ++links) CHECK(bonds.count({f.first + k, f.first + k + 1}) == 1);
    CHECK(links == s.fibers.size() * 9);
    std::size_t per_group = 0;
    for (const GroupCount& g : s.report.groups) per_group += g.bonds;
    CHECK(per_group == s.bonds.size());
    CHECK(s.report.matrix_coordination_number > 4.0);
  }

  SUBCASE("every contact of the ready simulation has the law of Table 1") {
    const Specimen& s = built();
    auto sim = make_study_simulation(s, integrator::CentralDifference{0.7});
    CHECK(sim.bond_count() == s.bonds.size());
    sim.step(1e-9);  // finds the touching pairs that are not bonded
    const auto& p = sim.particles();
    auto name = [&](std::uint32_t i, std::uint32_t j) {
      std::string a = phase_names()[p.phase[i]], b = phase_names()[p.phase[j]];
      if (a > b) std::swap(a, b);
      return a + "-" + b;
    };
    std::map<std::string, std::size_t> seen;
    const auto& lin = sim.contacts<contact::Linear>();
    for (std::size_t c = 0; c < lin.size(); ++c) {
      const std::string g = name(lin.i[c], lin.j[c]);
      ++seen["linear:" + g];
      // Table 1: linear with friction between different fibres, fibre–aggregate, aggregate–aggregate.
      CHECK((g == "aggregate-fiber" || g == "aggregate-aggregate" || g == "fiber-fiber"));
      if (g == "fiber-fiber") CHECK(s.fiber[lin.i[c]] != s.fiber[lin.j[c]]);
    }
    const auto& lpb = sim.contacts<contact::LinearParallelBond>();
    for (std::size_t c = 0; c < lpb.size(); ++c) {
      const std::string g = name(lpb.i[c], lpb.j[c]);
      ++seen["linear_parallel_bond:" + g];
      // Matrix–matrix, ITZ and inside a fibre; a fibre's contacts are its bonded links.
      CHECK((g == "matrix-matrix" || g == "aggregate-matrix" || g == "fiber-fiber"));
      if (g == "fiber-fiber") {
        CHECK(s.fiber[lpb.i[c]] == s.fiber[lpb.j[c]]);
        CHECK(contact::LinearParallelBond::is_bonded(lpb.state[c]));
      }
    }
    const auto& soft = sim.contacts<contact::SoftBond>();
    for (std::size_t c = 0; c < soft.size(); ++c) {
      const std::string g = name(soft.i[c], soft.j[c]);
      ++seen["soft_bond:" + g];
      CHECK(g == "fiber-matrix");
    }
    for (const auto& [k, n] : seen) MESSAGE(k << ": " << n);
    CHECK(seen["linear_parallel_bond:matrix-matrix"] > 0);
    CHECK(seen["linear_parallel_bond:aggregate-matrix"] > 0);
    CHECK(seen["linear_parallel_bond:fiber-fiber"] == s.fibers.size() * 9);
    CHECK(seen["soft_bond:fiber-matrix"] > 0);
    // The bonded specimen holds together for a few steps of its own time step.
    const double dt = 0.3 * sim.critical_time_step().critical;
    for (int k = 0; k < 20; ++k) sim.step(dt);
    CHECK(sim.bond_count() == s.bonds.size());
    CHECK(sim.cracks().size() == 0);
  }

  SUBCASE("a saved specimen reloads bit for bit, and VTK is written") {
    const Specimen& s = built();
    const std::filesystem::path dir = scratch_dir("specimen_save");
    save_specimen(s, dir / "specimen.json");
    CHECK(std::filesystem::exists(dir / "specimen.bin"));
    const Specimen back = load_specimen(dir / "specimen.json");
    CHECK(specimen_state_bytes(back) == specimen_state_bytes(s));
    CHECK(specimen_metadata(back, "specimen.bin") == specimen_metadata(s, "specimen.bin"));
    CHECK(to_json(back.spec) == to_json(s.spec));
    // Saving the loaded one gives the same files, byte for byte.
    save_specimen(back, dir / "again.json");
    auto read = [](const std::filesystem::path& f) {
      std::ifstream in(f, std::ios::binary);
      std::stringstream b;
      b << in.rdbuf();
      return b.str();
    };
    CHECK(read(dir / "again.bin") == read(dir / "specimen.bin"));
    // A loaded specimen makes the same simulation.
    auto a = make_study_simulation(s, integrator::CentralDifference{0.7});
    auto b = make_study_simulation(back, integrator::CentralDifference{0.7});
    a.step(1e-9), b.step(1e-9);
    CHECK(a.contact_count() == b.contact_count());
    CHECK(std::memcmp(a.particles().x.data(), b.particles().x.data(), a.particles().size() * sizeof(double)) == 0);
    // A state file of another layout is refused.
    {
      std::ofstream bad(dir / "specimen.bin", std::ios::binary | std::ios::trunc);
      bad << "not a specimen";
    }
    CHECK_THROWS_AS(load_specimen(dir / "specimen.json"), InputError);

    write_vtu(s, dir / "specimen.vtu");
    const std::string vtu = read(dir / "specimen.vtu");
    CHECK(vtu.find("NumberOfPoints=\"" + std::to_string(s.particles.size()) + "\"") != std::string::npos);
    for (const char* field : {"Name=\"radius\"", "Name=\"phase\"", "Name=\"body\"", "Name=\"fiber\""})
      CHECK(vtu.find(field) != std::string::npos);
    std::filesystem::remove_all(dir);
  }

  SUBCASE("the report is complete and in JSON with target/achieved pairs") {
    const Json j = to_json(built().report);
    for (const char* k : {"aggregate_volume_fraction", "fiber_volume_fraction", "matrix_porosity"}) {
      REQUIRE(j.contains(k));
      CHECK(j[k].contains("target"));
      CHECK(j[k].contains("achieved"));
    }
    for (const char* k : {"phases", "groups", "coordination_number", "fiber_orientation_tensor", "aggregate_shape",
                          "unbalanced_force_ratio", "seed", "build_time_s"})
      CHECK(j.contains(k));
    CHECK(j["groups"].size() == 6);
    CHECK(j["aggregate_shape"]["count"].get<std::size_t>() == built().aggregates.size());
    CHECK(j["aggregate_shape"]["elongation"]["mean"].get<double>() > 0.5);
    const Vec3 e = built().report.fiber_orientation_eigenvalues;
    CHECK(e.sum() == sfrcdem::testing::approx(1.0));
    CHECK(report_from_json(j).particle_count == built().report.particle_count);
  }
}

TEST_CASE("builder: fractions that cannot be placed give a clear error") {
  SpecimenSpec s = small_spec();
  s.aggregate.volume_fraction = 0.5;
  s.aggregate.max_attempts = 2000;
  SpecimenBuilder b(s);
  b.prepare_templates();
  try {
    b.place_aggregates();
    FAIL("expected an InputError");
  } catch (const InputError& e) {
    const std::string m = e.what();
    CHECK(m.find("aggregate.volume_fraction 0.5 cannot be reached") != std::string::npos);
    CHECK(m.find("fraction placed") != std::string::npos);
  }
}

// ---- aggregate growth (aggregate.placement_scale < 1) -------------------------------------------

namespace {

/// 40 % of 4–6.3 mm aggregates in a 20 mm × 40 mm cylinder (random placement at full size stalls
/// well below that), with 0 or 3 % of 12 mm fibres placed first; trimmed templates and fills.
SpecimenSpec growth_spec(double fiber_fraction, double placement_scale) {
  Json j = Json::parse(R"({
    "seed": 7,
    "domain": {"shape": "cylinder", "diameter": 0.02, "height": 0.04},
    "aggregate": {"volume_fraction": 0.40, "sieve_curve": [[0.004, 0], [0.0063, 100]],
                  "templates": {"template_count": 3}, "pebble_fill": {"max_pebbles": 80}},
    "fiber": {"balls_per_fiber": 12, "placement": "before_aggregates"}
  })");
  j["fiber"]["volume_fraction"] = fiber_fraction;
  j["aggregate"]["placement_scale"] = placement_scale;
  return spec_from_json(j);
}

/// Steps 1–3 (templates, fibres first, aggregates placed small and grown, settling).
SpecimenBuilder grown_inclusions(const SpecimenSpec& spec) {
  SpecimenBuilder b(spec);
  b.prepare_templates();
  b.place_fibers();
  b.place_aggregates();
  b.settle_inclusions();
  return b;
}

/// Aggregate pairs whose polyhedra intersect (exact separating-axis test) and the least separation.
std::pair<std::size_t, double> polyhedron_overlaps(const SpecimenBuilder& b) {
  std::size_t overlaps = 0;
  double least = 1e300;
  const auto& a = b.aggregates();
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = i + 1; j < a.size(); ++j) {
      if ((a[i].shape.center - a[j].shape.center).norm() >= a[i].shape.bounding_radius + a[j].shape.bounding_radius) continue;
      const double sep = builder_detail::separation(a[i].shape, a[j].shape);
      least = std::min(least, sep);
      if (sep < 0) ++overlaps;
    }
  return {overlaps, least};
}

void check_grown(const SpecimenBuilder& b, double fiber_fraction) {
  const SpecimenSpec& s = b.spec();
  const double V = s.domain.volume();
  double v_agg = 0.0;
  for (const auto& g : b.aggregates()) v_agg += g.union_volume;
  const auto [overlaps, least] = polyhedron_overlaps(b);
  MESSAGE("aggregates " << b.aggregates().size() << ": fraction " << v_agg / V << ", least polyhedron separation "
                        << least << " m; fibres " << b.fibers().size() << ", deleted " << b.report().fibers_deleted
                        << "; growth " << b.report().aggregate_growth_iterations << " iterations, "
                        << b.report().aggregate_growth_contacts << " margin contacts left");
  CHECK(std::abs(v_agg / V - 0.40) <= 0.002);
  CHECK(overlaps == 0);
  // Every aggregate grew to its full sieve size (within the curve) and stays in the mould.
  for (const auto& g : b.aggregates()) {
    CHECK(g.placement.sieve_size >= 0.004 * (1 - 1e-12));
    CHECK(g.placement.sieve_size <= 0.0063 * (1 + 1e-12));
    for (const Vec3& v : g.shape.vertices) {
      CHECK(std::hypot(v.x(), v.y()) <= 0.01 + 1e-9);
      CHECK(v.z() >= -1e-9);
      CHECK(v.z() <= 0.04 + 1e-9);
    }
  }
  // Fibres: on target (within one fibre), none inside an aggregate, none deleted.
  const double per_fiber = s.fiber.fiber_volume() / V;
  CHECK(std::abs(static_cast<double>(b.fibers().size()) * per_fiber - fiber_fraction) <= per_fiber);
  CHECK(b.report().fibers_deleted == 0);
  for (const auto& f : b.fibers())
    for (const Vec3& c : f.balls)
      for (const auto& g : b.aggregates()) CHECK(g.shape.max_plane_distance(c) > 0.0);
}

}  // namespace

TEST_CASE("builder: aggregates grown from a reduced placement reach 0.40 (no fibres)") {
  const SpecimenBuilder b = grown_inclusions(growth_spec(0.0, 0.8));
  check_grown(b, 0.0);
  // Same spec, same aggregates, bit for bit (no random choice in the growth).
  const SpecimenBuilder again = grown_inclusions(growth_spec(0.0, 0.8));
  REQUIRE(again.aggregates().size() == b.aggregates().size());
  for (std::size_t k = 0; k < b.aggregates().size(); ++k) {
    CHECK(again.aggregates()[k].placement.position == b.aggregates()[k].placement.position);
    CHECK(again.aggregates()[k].placement.orientation.coeffs() == b.aggregates()[k].placement.orientation.coeffs());
  }
}

TEST_CASE("builder: aggregates grown from a reduced placement reach 0.40 around 3 % fibres") {
  check_grown(grown_inclusions(growth_spec(0.03, 0.6)), 0.03);
}

TEST_CASE("builder: without growth the same 0.40 cannot be placed; a bad placement_scale is named") {
  SpecimenSpec s = growth_spec(0.0, 1.0);
  s.aggregate.max_attempts = 2000;
  SpecimenBuilder b(s);
  b.prepare_templates();
  CHECK_THROWS_AS(b.place_aggregates(), InputError);
  Json j = to_json(growth_spec(0.0, 0.8));
  j["aggregate"]["placement_scale"] = 0.3;
  try {
    (void)spec_from_json(j);
    FAIL("expected an InputError");
  } catch (const InputError& e) {
    CHECK(std::string(e.what()).find("aggregate.placement_scale") != std::string::npos);
  }
  j["aggregate"]["placement_scale"] = 0.8;
  j["aggregate"]["growth_stages"] = 0;
  CHECK_THROWS_WITH_AS((void)spec_from_json(j), doctest::Contains("aggregate.growth_stages"), InputError);
  j["aggregate"]["growth_stages"] = 10;
  CHECK(spec_from_json(j).aggregate.placement_scale == 0.8);
}
