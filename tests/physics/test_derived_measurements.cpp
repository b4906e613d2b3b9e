// The derived measurements of a specimen (observe/fragments.hpp, contact_census.hpp,
// fiber_stress.hpp, damage_section.hpp; lab/specimen_outputs.hpp), each against what must hold
// if it measures what it says:
//   * an intact specimen has the pieces its bond list joins (one, but for the bodies its builder left
//     without a bond and the odd island of a few bodies bonded to each other only), and
//     a specimen without bonds is as many fragments as it has bodies (clumps counted once);
//   * an unloaded specimen keeps every contact: its residual-contact ratio is 1, core included;
//   * a fibre bond pulled apart carries tension equal to the force its ball feels, over πr²;
//   * under uniaxial compression, fibres along the load axis are compressed and fibres across
//     it stretched (the lateral expansion), as the study reports (Fig. 26);
//   * a damage section as thick and wide as the specimen holds every crack and every intact
//     bond once; an intact specimen has no damage.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "sfrcdem/io/group_table_json.hpp"
#include "sfrcdem/lab/calibration.hpp"
#include "sfrcdem/lab/specimen_outputs.hpp"
#include "sfrcdem/lab/uniaxial_compression.hpp"
#include "sfrcdem/specimen/builder.hpp"
#include "support/approx.hpp"
#include "support/specimens.hpp"
#include "support/scenes.hpp"

using namespace sfrcdem;
using sfrcdem::testing::rel;

namespace {

const specimen::Specimen& four_phase() { return sfrcdem::testing::four_phase_specimen(); }
const std::vector<std::string>& kGroups = sfrcdem::testing::kSfrcGroupNames;

/// Bodies of a specimen counted from its own records: aggregates once, every other particle.
std::size_t bodies_of(const specimen::Specimen& s) {
  std::size_t pebbles = 0;
  for (std::size_t b = 0; b < s.particles.clumps.size(); ++b) pebbles += s.particles.clumps.pebble_count[b];
  return s.particles.clumps.size() + (s.particles.size() - pebbles);
}

/// Free balls the specimen's bond list never names (rattlers of the packing).
std::size_t unbonded_free_balls(const specimen::Specimen& s) {
  std::set<std::uint32_t> named;
  for (const auto& b : s.bonds) named.insert(b.a), named.insert(b.b);
  std::size_t n = 0;
  for (std::uint32_t i = 0; i < s.particles.size(); ++i) n += s.particles.body[i] == core::kNoBody && !named.count(i);
  return n;
}

/// Clumps none of whose pebbles the bond list names.
std::size_t unbonded_clumps(const specimen::Specimen& s) {
  std::set<std::uint32_t> named;
  for (const auto& b : s.bonds) named.insert(b.a), named.insert(b.b);
  std::size_t n = 0;
  const auto& c = s.particles.clumps;
  for (std::size_t b = 0; b < c.size(); ++b) {
    bool any = false;
    for (std::uint32_t k = 0; k < c.pebble_count[b]; ++k) any = any || named.count(c.first_pebble[b] + k);
    n += !any;
  }
  return n;
}

struct BondPieces {
  std::size_t count = 0, largest = 0, single = 0;
};

/// The connected pieces of a specimen's bodies through its bond list (clumps as one body).
BondPieces bond_pieces(const specimen::Specimen& s) {
  const auto& c = s.particles.clumps;
  std::vector<std::size_t> owner(s.particles.size());
  for (std::size_t i = 0; i < owner.size(); ++i) owner[i] = c.size() + i;
  for (std::size_t b = 0; b < c.size(); ++b)
    for (std::uint32_t k = 0; k < c.pebble_count[b]; ++k) owner[c.first_pebble[b] + k] = b;
  std::vector<std::size_t> root(c.size() + s.particles.size());
  for (std::size_t k = 0; k < root.size(); ++k) root[k] = k;
  auto find = [&](std::size_t x) {
    while (root[x] != x) x = root[x] = root[root[x]];
    return x;
  };
  for (const auto& bond : s.bonds) root[find(owner[bond.a])] = find(owner[bond.b]);
  std::vector<std::size_t> size(root.size(), 0);
  std::set<std::size_t> bodies(owner.begin(), owner.end());
  for (std::size_t body : bodies) ++size[find(body)];
  BondPieces out;
  for (std::size_t n : size) {
    if (n == 0) continue;
    ++out.count;
    out.largest = std::max(out.largest, n);
    out.single += n == 1;
  }
  return out;
}

}  // namespace

TEST_CASE("fragments: an intact specimen is one piece, a specimen without bonds one piece per body") {
  const specimen::Specimen& s = four_phase();
  REQUIRE(s.aggregates.size() > 0);
  REQUIRE(s.fibers.size() > 0);
  auto intact = specimen::make_simulation(s, io::calibrated_group_table(), integrator::CentralDifference(0.7));
  const observe::FragmentCensus f = observe::fragments(intact);
  const std::size_t loose = unbonded_free_balls(s) + unbonded_clumps(s);
  // The pieces counted independently: bodies joined through the specimen's bond list (union-find
  // over its own records). Besides the bodies without a bond, a packing bonded by gap tolerance
  // can hold a few bodies bonded to each other only (an island), so this, not "1 + loose", is
  // what an intact specimen's census must give.
  const BondPieces pieces = bond_pieces(s);
  MESSAGE("bodies ", f.bodies, ", fragments ", f.count(), ", bodies without a bond ", loose, ", pieces by the bond list ",
          pieces.count, " (largest ", pieces.largest, ", single bodies ", pieces.single, ")");
  CHECK(f.bodies == bodies_of(s));
  CHECK(f.count() == pieces.count);
  CHECK(f.count_up_to(1) == pieces.single);
  CHECK(pieces.single >= loose);
  CHECK(f.fragments.front().bodies == pieces.largest);
  CHECK(f.largest_mass_fraction() > 0.99);
  CHECK(f.largest_mass_fraction() <= 1.0);
  double mass = 0.0;
  for (const auto& fr : f.fragments) mass += fr.mass;
  CHECK(mass == rel(f.mass));

  specimen::Specimen bare = s;
  bare.bonds.clear();
  auto broken = specimen::make_simulation(bare, io::calibrated_group_table(), integrator::CentralDifference(0.7));
  REQUIRE(broken.bond_count() == 0);
  const observe::FragmentCensus g = observe::fragments(broken);
  CHECK(g.count() == bodies_of(s));
  CHECK(g.count_up_to(1) == g.count());
  // The largest piece of a bondless specimen is its heaviest aggregate.
  double heaviest = 0.0;
  for (std::size_t b = 0; b < s.particles.clumps.size(); ++b) heaviest = std::max(heaviest, s.particles.clumps.real_mass[b]);
  CHECK(g.fragments.front().mass == rel(heaviest));
}

TEST_CASE("residual contacts: an unloaded specimen at rest keeps every contact, in the core too") {
  const specimen::Specimen& s = four_phase();
  auto sim = specimen::make_simulation(s, io::calibrated_group_table(), integrator::CentralDifference(0.7));
  const observe::SpecimenAxes axes = observe::specimen_axes(s.particles, Vec3::UnitZ());
  CHECK(axes.axis == Vec3::UnitZ());
  CHECK(axes.radius == rel(0.008, 0.05));       // the mould's radius, to the aggregates' pebble margins
  CHECK(axes.half_length == rel(0.012, 0.02));  // half its height
  const double dt = 0.5 * sim.critical_time_step().critical;
  sim.step(dt);
  const observe::ContactCensus before = observe::contact_census(sim, axes);
  for (int k = 0; k < 300; ++k) sim.step(dt);
  const observe::ContactCensus after = observe::contact_census(sim, axes);
  MESSAGE("contacts ", before.contacts, " (core ", before.core_contacts, "), bonds ", before.bonds);
  REQUIRE(before.core_contacts > 0);
  CHECK(before.core_contacts < before.contacts);
  // The core is a quarter of the section and half the length: about 1/8 of the volume.
  CHECK(static_cast<double>(before.core_contacts) / static_cast<double>(before.contacts) == rel(0.125, 0.5));
  CHECK(before.bonds == sim.bond_count());
  CHECK(observe::ratio(after.contacts, before.contacts) == 1.0);
  CHECK(observe::ratio(after.core_contacts, before.core_contacts) == 1.0);
  CHECK(observe::ratio(after.bonds, before.bonds) == 1.0);
}

TEST_CASE("fibre stress: a bond pulled apart carries the tension its ball feels, over the fibre's section") {
  // Two fibre balls bonded, ball 0 held, ball 1 moved away along x at a fixed speed: after a
  // few steps the bond's axial force is the force the engine applied to ball 1, reversed.
  const double r = 0.0004;
  core::ParticleStore store;
  store.add_ball(testing::ball({0, 0, 0}, r, 7800.0));
  store.add_ball(testing::ball({2 * r, 0, 0}, r, 7800.0));
  store.set_fixed(0, true);
  store.set_fixed(1, true);
  store.set_velocity(1, Vec3(1e-3, 0, 0));
  contact::LinearParallelBondParams bond;
  bond.normal_stiffness = 1e6;  // a linear part too, which must not count in tension
  bond.shear_stiffness = 5e5;
  bond.bond_effective_modulus = 200e9;
  bond.bond_stiffness_ratio = 2.0;
  bond.bond_tensile_strength = 1e12;
  bond.bond_cohesion = 1e12;
  bond.bond_friction_angle = 30.0;
  core::GroupTable<contact::Linear, contact::LinearParallelBond> groups({"fiber"});
  groups.set_unbonded<contact::Linear>(0, 0, contact::LinearParams{});
  groups.set_bonded<contact::LinearParallelBond>(0, 0, bond);
  Simulation<ContactLaws<contact::Linear, contact::LinearParallelBond>, integrator::VelocityVerlet> sim(
      std::move(store), std::move(groups), {});
  REQUIRE(sim.install_bonds(1e-9) == 1);
  const double dt = 1e-8;
  for (int k = 0; k < 50; ++k) sim.step(dt);
  observe::SpecimenAxes axes;
  axes.radius = 1e-3, axes.half_length = 1e-3;
  const std::int32_t ids[] = {0, 0};
  const observe::FiberClasses fibers = observe::classify_fibers(sim.particles(), ids, axes);
  REQUIRE(fibers.fibers() == 1);
  CHECK(!fibers.along[0]);  // along x, across the z axis
  const auto bonds = observe::fiber_bond_stresses(sim, fibers);
  REQUIRE(bonds.size() == 1);
  const double applied = -sim.particles().fx[1];  // the bond pulls ball 1 back
  MESSAGE("axial force ", bonds[0].axial_force, " N, force on ball 1 ", sim.particles().fx[1], " N");
  CHECK(bonds[0].axial_force > 0);
  CHECK(bonds[0].axial_force == rel(applied, 1e-9));
  CHECK(bonds[0].axial_stress == rel(applied / (std::numbers::pi * r * r), 1e-9));
  // And it is the bond's stiffness times the elongation, (Ē*/L)·πr² with L = 2r: the linear
  // spring beside it acts only while the balls overlap, so it carries no tension.
  const double elongation = sim.particles().x[1] - 2 * r;
  const double stiffness = 200e9 / (2 * r) * std::numbers::pi * r * r;
  CHECK(bonds[0].axial_force == rel(stiffness * elongation, 1e-6));
}

TEST_CASE("compression: fibres along the load are compressed, across it stretched; sections hold every bond once") {
  const specimen::Specimen& s = four_phase();
  const specimen::SpecimenGroups weak = sfrcdem::testing::weak_calibrated_groups();
  const lab::UniaxialCompressionParams p = sfrcdem::testing::short_compression_params();
  lab::UniaxialCompression test(s, weak, p);

  // The classes agree with the specimen's own fibre directions.
  const observe::SpecimenProbe probe = specimen::specimen_probe(s);
  REQUIRE(probe.fibers.fibers() == s.fibers.size());
  std::size_t along = 0;
  for (std::size_t k = 0; k < s.fibers.size(); ++k) {
    CHECK(bool(probe.fibers.along[k]) == (std::abs(s.fiber_direction(k).z()) >= observe::kAlongCosine));
    along += probe.fibers.along[k];
  }
  MESSAGE(s.fibers.size(), " fibres, ", along, " along the axis");
  REQUIRE(along > 0);
  REQUIRE(along < s.fibers.size());

  const lab::UniaxialCompressionResult r = test.run();
  const observe::SpecimenHistory& h = r.history;
  REQUIRE(h.rows() > 10);
  const std::size_t pk = r.peak_index;
  const double along_at_peak = h.at(pk, "fiber_stress_along_mean_pa"), across_at_peak = h.at(pk, "fiber_stress_across_mean_pa");
  MESSAGE("at the peak (", r.ucs / 1e6, " MPa): fibres along ", along_at_peak / 1e6, " MPa, across ", across_at_peak / 1e6,
          " MPa; fragments at the end ", h.at(h.rows() - 1, "fragments"));
  CHECK(along_at_peak < 0);
  CHECK(across_at_peak > 0);
  CHECK(h.at(pk, "fiber_stress_min_pa") <= along_at_peak);
  CHECK(h.at(pk, "fiber_stress_max_pa") >= across_at_peak);
  // Every row: the core is part of the whole, and a failing specimen never gains bonds.
  for (std::size_t i = 0; i < h.rows(); ++i) {
    CHECK(h.at(i, "contacts_core") <= h.at(i, "contacts"));
    CHECK(h.at(i, "fragments") >= 1);
    if (i > 0) CHECK(h.at(i, "bonds_core") <= h.at(i - 1, "bonds_core"));
  }
  const auto& sim = test.simulation();
  CHECK(h.at(h.rows() - 1, "fragments") == static_cast<double>(observe::fragments(sim).count()));

  // A section as thick as the specimen (and a margin for the cracks' positions at break) over
  // its whole width holds every crack and every intact bond once.
  const observe::SpecimenAxes& axes = h.probe()->axes;
  observe::SpecimenAxes wide = axes;
  wide.radius *= 1.5;
  const observe::DamageSection all = observe::damage_section(sim, wide, 0.0, 4.0 * axes.half_length, 16, 1);
  std::size_t intact = 0, broken = 0, itz = 0;
  for (std::size_t k = 0; k < all.intact.size(); ++k) intact += all.intact[k], broken += all.broken[k], itz += all.broken_itz[k];
  CHECK(intact == sim.bond_count());
  CHECK(broken == sim.cracks().size());
  CHECK(itz == sim.cracks().count(std::uint32_t{1}));
  REQUIRE(broken > 0);
  // The middle slab, as written to damage_section.csv: damage in [0, 1] where bonds were.
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "sfrcdem_test_derived";
  std::filesystem::create_directories(dir);
  const io::Json j = lab::write_specimen_outputs(sim, h, dir);
  CHECK(j.at("fragments").get<double>() == h.at(h.rows() - 1, "fragments"));
  CHECK(j.at("residual_contact_ratio").get<double>() == rel(h.at(h.rows() - 1, "contacts") / h.at(0, "contacts")));
  CHECK(j.at("residual_contact_ratio").get<double>() < 1.0);
  CHECK(j.at("fiber_stress").at("all").at("bonds").get<double>() == h.at(h.rows() - 1, "fiber_bonds"));
  const double damage = j.at("damage_section").at("damage").get<double>();
  CHECK(damage > 0);
  CHECK(damage < 1);
  for (const char* f : {"fragments.csv", "fiber_bonds.csv", "damage_section.csv"}) {
    CHECK(std::filesystem::file_size(dir / f) > 40);
  }
  std::filesystem::remove_all(dir);

  // The intact specimen has no damage anywhere.
  auto fresh = specimen::make_simulation(s, weak, integrator::CentralDifference(0.7));
  const observe::DamageSection none = observe::damage_section(fresh, axes, 0.0, 0.2 * axes.half_length, 12, 1);
  std::size_t with_bonds = 0;
  for (std::size_t row = 0; row < none.cells; ++row)
    for (std::size_t col = 0; col < none.cells; ++col)
      if (!std::isnan(none.damage(row, col))) {
        ++with_bonds;
        CHECK(none.damage(row, col) == 0.0);
      }
  CHECK(with_bonds > 0);
}
