// The specimen history (observe/specimen_history.hpp) of a compression test on a small
// four-phase specimen and of an SHPB test: what must hold at every row if the bookkeeping is
// right —
//   * the absorbed energy by phase (ITZ, matrix, fibre–matrix, fibre, other) adds up to the
//     total, which is the ledger's kinetic + strain + dissipated − local damping;
//   * every crack of a group is one bond of that group lost (no bond is installed during a test);
//   * a group's cracks are the sum of its cracks by mode;
//   * strain energy splits into linear springs and bonds, the bond part within [0, total];
//   * the last row is the state the test ends in (its end-of-run energy report);
//   * the transition term (contact start/end mismatch) stays small against the strain energy.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "sfrcdem/io/group_table_json.hpp"
#include "sfrcdem/lab/calibration.hpp"
#include "sfrcdem/lab/uniaxial_compression.hpp"
#include "sfrcdem/observe/specimen_history.hpp"
#include "sfrcdem/specimen/builder.hpp"
#include "support/approx.hpp"
#include "support/specimens.hpp"
#include "support/shpb_scenes.hpp"

using namespace sfrcdem;
using sfrcdem::testing::approx;

namespace {

const specimen::Specimen& four_phase() { return sfrcdem::testing::four_phase_specimen(); }
const std::vector<std::string>& kGroups = sfrcdem::testing::kSfrcGroupNames;

/// The checks every row must pass; returns how many rows failed one (0 expected).
std::size_t check_rows(const observe::SpecimenHistory& h, const std::vector<std::string>& groups) {
  std::size_t bad = 0;
  for (std::size_t i = 0; i < h.rows(); ++i) {
    const double total = h.at(i, "absorbed_total_j");
    const double parts = h.at(i, "absorbed_itz_j") + h.at(i, "absorbed_matrix_j") + h.at(i, "absorbed_fiber_matrix_j") +
                         h.at(i, "absorbed_fiber_j") + h.at(i, "absorbed_other_j");
    const double ledger = h.at(i, "kinetic_j") + h.at(i, "total_strain_j") + h.at(i, "slip_j") + h.at(i, "dashpot_j") +
                          h.at(i, "softening_j") + h.at(i, "broken_j") + h.at(i, "transition_j");
    const double scale = std::max({std::abs(total), std::abs(parts), 1e-300});
    bool ok = std::abs(parts - total) <= 1e-12 * scale && std::abs(ledger - total) <= 1e-12 * scale;
    ok = ok && h.at(i, "total_strain_j") == approx(h.at(i, "strain_j") + h.at(i, "bond_strain_j")).epsilon(1e-12);
    ok = ok && h.at(i, "bond_strain_j") >= 0 && h.at(i, "bond_strain_j") <= h.at(i, "total_strain_j") * (1 + 1e-12);
    for (const std::string& g : groups) {
      const double cracks = h.at(i, "cracks_" + g);
      ok = ok && cracks == h.at(i, "cracks_" + g + "_tension") + h.at(i, "cracks_" + g + "_shear") +
                               h.at(i, "cracks_" + g + "_softening_exhausted");
      ok = ok && h.at(0, "bonds_" + g) - h.at(i, "bonds_" + g) == cracks - h.at(0, "cracks_" + g);
      ok = ok && h.at(i, "bonds_" + g) <= h.at(i, "contacts_" + g);
    }
    if (!ok) ++bad;
  }
  return bad;
}

}  // namespace

TEST_CASE("group roles follow the phase pair in either order") {
  using observe::GroupRole;
  CHECK(observe::group_role("matrix", "aggregate") == GroupRole::itz);
  CHECK(observe::group_role("aggregate", "matrix") == GroupRole::itz);
  CHECK(observe::group_role("matrix", "matrix") == GroupRole::matrix);
  CHECK(observe::group_role("matrix", "fiber") == GroupRole::fiber_matrix);
  CHECK(observe::group_role("fiber", "fiber") == GroupRole::fiber);
  CHECK(observe::group_role("fiber", "aggregate") == GroupRole::other);
  CHECK(observe::group_role("aggregate", "aggregate") == GroupRole::other);
}

TEST_CASE("compression history: phases partition the absorbed energy, cracks are bonds lost, the last row is the end") {
  const specimen::Specimen& s = four_phase();
  REQUIRE(s.fibers.size() > 0);
  REQUIRE(s.aggregates.size() > 0);
  const specimen::SpecimenGroups weak = sfrcdem::testing::weak_calibrated_groups();
  const lab::UniaxialCompressionParams p = sfrcdem::testing::short_compression_params();
  const lab::UniaxialCompressionResult r = lab::uniaxial_compression(s, weak, p);
  const observe::SpecimenHistory& h = r.history;
  MESSAGE("rows ", h.rows(), ", UCS ", r.ucs / 1e6, " MPa, stop ", r.stop_reason);
  REQUIRE(h.rows() == r.samples.size());
  REQUIRE(h.rows() > 20);
  CHECK(check_rows(h, kGroups) == 0);

  // Row k is sample k's instant.
  bool aligned = true;
  for (std::size_t k = 0; k < h.rows(); ++k)
    aligned = aligned && h.at(k, "axial_stress_pa") == r.samples[k].axial_stress && h.at(k, "time_s") == r.samples[k].time;
  CHECK(aligned);

  // The last row is the end state: the same ledger as the test's end-of-run report.
  const std::size_t last = h.rows() - 1;
  CHECK(h.at(last, "kinetic_j") == r.energy.kinetic);
  CHECK(h.at(last, "total_strain_j") == r.energy.strain);
  CHECK(h.at(last, "bond_strain_j") == r.energy.bond_strain);
  CHECK(h.at(last, "broken_j") == r.energy.broken);
  CHECK(h.at(last, "residual_j") == r.energy.residual());

  // The physics the bookkeeping must see: bonds break in the ITZ, the matrix and the fibre–matrix
  // interface, each interface absorbs energy, the bonds hold most of the strain energy before
  // the peak (the parallel bonds are stiffer than the linear springs), the ledger closes and
  // its transition term is small.
  for (const char* g : {"matrix-matrix", "matrix-aggregate", "fiber-matrix"}) CHECK(h.at(last, std::string("cracks_") + g) > 0);
  for (const char* a : {"absorbed_itz_j", "absorbed_matrix_j", "absorbed_fiber_matrix_j", "absorbed_fiber_j"})
    CHECK(h.at(last, a) > 0);
  const std::size_t pk = r.peak_index;
  CHECK(h.at(pk, "bond_strain_j") > 0.5 * h.at(pk, "total_strain_j"));
  double worst_transition = 0.0, worst_residual = 0.0;
  for (std::size_t i = 1; i < h.rows(); ++i) {
    const double input = h.at(i, "initial_j") + h.at(i, "boundary_work_j") + h.at(i, "body_work_j");
    worst_transition = std::max(worst_transition, std::abs(h.at(i, "transition_j")) / input);
    worst_residual = std::max(worst_residual, std::abs(h.at(i, "residual_j")) / input);
  }
  MESSAGE("worst |transition| / input ", worst_transition, ", worst |residual| / input ", worst_residual);
  CHECK(worst_transition < 0.01);
  CHECK(worst_residual < 0.01);

  // The CSV carries every column at full precision.
  std::istringstream csv(h.csv());
  std::string header, first;
  std::getline(csv, header);
  std::getline(csv, first);
  CHECK(header.rfind("time_s,axial_strain,axial_stress_pa,lateral_strain,contacts,", 0) == 0);
  CHECK(static_cast<std::size_t>(std::count(header.begin(), header.end(), ',')) + 1 == h.names().size());
  CHECK(static_cast<std::size_t>(std::count(first.begin(), first.end(), ',')) + 1 == h.names().size());
}

TEST_CASE("SHPB history: rows every history_stride DEM steps to the end of the coupled phase, with the same sums") {
  shpb::SplitHopkinsonBarParams p = sfrcdem::testing::shpb_setup();
  p.history_stride = 20;
  shpb::SplitHopkinsonBar<sfrcdem::testing::BondedShpbSim> test(p, sfrcdem::testing::breaking_lattice());
  shpb::ShpbRunOptions quiet;
  quiet.print_warnings = false;
  test.run(quiet);
  const observe::SpecimenHistory& h = test.history();
  REQUIRE(h.rows() > 10);
  CHECK(check_rows(h, {"matrix-matrix"}) == 0);
  const std::size_t last = h.rows() - 1;
  CHECK(h.at(last, "time_s") == test.samples().back().time);
  CHECK(h.at(last, "cracks_matrix-matrix") == static_cast<double>(test.specimen().cracks().size()));
  CHECK(h.at(last, "cracks_matrix-matrix") > 0);
  // One phase: all of the absorbed energy is the matrix's (its contacts and its kinetic energy)
  // but for the platens' contact springs.
  for (std::size_t i = 0; i < h.rows(); ++i) {
    const double platens = h.at(i, "absorbed_other_j");
    CHECK(platens >= 0);
    CHECK(h.at(i, "absorbed_itz_j") == 0);
    CHECK(h.at(i, "absorbed_fiber_matrix_j") == 0);
  }
  CHECK(h.at(last, "force_incident_n") == test.samples().back().force_incident);
}

TEST_CASE("specimen history: a saved history reads back the same and a corrupt one is refused") {
  shpb::SplitHopkinsonBarParams p = sfrcdem::testing::shpb_setup();
  p.history_stride = 200;
  shpb::SplitHopkinsonBar<sfrcdem::testing::BondedShpbSim> test(p, sfrcdem::testing::breaking_lattice());
  shpb::ShpbRunOptions quiet;
  quiet.print_warnings = false;
  test.run(quiet);
  std::ostringstream out(std::ios::binary);
  io::BinaryWriter w(out);
  test.history().save(w);
  observe::SpecimenHistory back;
  {
    std::istringstream in(out.str(), std::ios::binary);
    io::BinaryReader r(in, "history.bin");
    back.load(r);
  }
  CHECK(back.csv() == test.history().csv());
  // Drop one value: the values no longer fill whole rows.
  observe::SpecimenHistory shorter;
  std::string bytes = out.str();
  // The value count is the 8 bytes before the values; make it one less and cut the last value.
  const std::size_t values = test.history().rows() * test.history().names().size();
  const std::size_t count_at = bytes.size() - values * sizeof(double) - sizeof(std::uint64_t);
  std::uint64_t n = 0;
  std::memcpy(&n, bytes.data() + count_at, sizeof n);
  REQUIRE(n == values);
  --n;
  std::memcpy(bytes.data() + count_at, &n, sizeof n);
  bytes.resize(bytes.size() - sizeof(double));
  std::istringstream in(bytes, std::ios::binary);
  io::BinaryReader r(in, "history.bin");
  CHECK_THROWS_WITH(shorter.load(r), doctest::Contains("do not fill rows"));
}
