// io/energy_report_json.hpp: the ledger as results.json writes it. Every term by its own key, a
// residual that closes the balance as docs/model.md §5 states it (written out here term by
// term, not through EnergyReport::residual), and each group's terms under by_group.
#include <doctest/doctest.h>

#include "sfrcdem/io/energy_report_json.hpp"
#include "support/approx.hpp"

using namespace sfrcdem;
using sfrcdem::testing::approx;

TEST_CASE("energy report JSON: every term, the balance's residual, the groups") {
  observe::EnergyReport e;
  // Distinct powers of two, so a term written under another key (or twice) shows.
  e.kinetic = 1, e.strain = 2, e.bond_strain = 0.5, e.slip = 4, e.dashpot = 8, e.softening = 16;
  e.broken = 32, e.transition = 64, e.local_damping = 128, e.boundary_work = 1024, e.body_work = 2048;
  e.initial = 4096;
  observe::GroupEnergy g;
  g.name = "matrix-fiber";
  g.strain = 3, g.bond_strain = 1.5;
  g.dissipated.slip = 5, g.dissipated.dashpot = 6, g.dissipated.softening = 7, g.dissipated.broken = 9;
  g.dissipated.transition = 10;
  e.groups.push_back(g);

  const io::Json j = io::energy_report_json(e);
  const char* keys[] = {"kinetic", "strain", "bond_strain", "slip", "dashpot", "softening", "broken", "transition",
                        "local_damping", "boundary_work", "body_work", "initial"};
  const double values[] = {1, 2, 0.5, 4, 8, 16, 32, 64, 128, 1024, 2048, 4096};
  for (std::size_t k = 0; k < std::size(keys); ++k) CHECK(j.at(keys[k]).get<double>() == values[k]);
  // input (initial + boundary + body) − stored (kinetic + strain) − dissipated (slip, dashpot,
  // softening, broken, transition, local damping); bond_strain is part of strain, not added.
  const double residual = (4096 + 1024 + 2048) - (1 + 2) - (4 + 8 + 16 + 32 + 64 + 128);
  CHECK(j.at("residual").get<double>() == approx(residual).epsilon(1e-15));
  const io::Json& fm = j.at("by_group").at("matrix-fiber");
  CHECK(fm.at("strain").get<double>() == 3);
  CHECK(fm.at("bond_strain").get<double>() == 1.5);
  CHECK(fm.at("slip").get<double>() == 5);
  CHECK(fm.at("dashpot").get<double>() == 6);
  CHECK(fm.at("softening").get<double>() == 7);
  CHECK(fm.at("broken").get<double>() == 9);
  CHECK(fm.at("transition").get<double>() == 10);
  CHECK(j.at("by_group").size() == 1);
}
