#pragma once
// A small bonded specimen between SHPB bars whose bonds break under the pulse: the fixture of
// the SHPB checkpoint, stop-request and stability-guard tests.
#include <cmath>
#include <utility>

#include <sfrcdem/engine.hpp>
#include <sfrcdem/shpb/split_hopkinson_bar.hpp>

#include "support/scenes.hpp"

namespace sfrcdem::testing {

using ShpbPlaten = shpb::BarInterface<contact::Linear>;
using BondedShpbSim = Simulation<ContactLaws<contact::Linear, contact::LinearParallelBond>, integrator::VelocityVerlet,
                                 ShpbPlaten, ShpbPlaten>;

/// A length×side×side bonded lattice (r = 1 mm, 6×4×4 by default) whose bonds break under the
/// pulse, so the resumed part has cracks, contacts that open and close, and platen contacts
/// that change.
inline BondedShpbSim breaking_lattice(int length = 6, int side = 4) {
  core::ParticleStore store;
  const double r = 1e-3, s = 2 * r, middle = 0.5 * (side - 1);
  for (int i = 0; i < length; ++i)
    for (int j = 0; j < side; ++j)
      for (int k = 0; k < side; ++k) {
        // Jittered by up to ±0.1 r, so contacts are oblique and bonds fail in tension and shear.
        const double h = std::sin(12.9898 * i + 78.233 * j + 37.719 * k) * 43758.5453;
        const double u = h - std::floor(h), v = 10 * h - std::floor(10 * h), w = 100 * h - std::floor(100 * h);
        store.add_ball(ball({(i + 0.5) * s + 0.2 * r * (u - 0.5), (j - middle) * s + 0.2 * r * (v - 0.5),
                             (k - middle) * s + 0.2 * r * (w - 0.5)},
                            r, 3000.0));
      }
  contact::LinearParallelBondParams bond;
  bond.effective_modulus = 10e9;
  bond.stiffness_ratio = 1.5;
  bond.friction = 0.5;
  bond.normal_damping_ratio = 0.2;
  bond.bond_effective_modulus = 24e9;
  bond.bond_stiffness_ratio = 1.5;
  bond.bond_tensile_strength = 20e6;
  bond.bond_cohesion = 30e6;
  bond.bond_friction_angle = 30.0;
  core::GroupTable<contact::Linear, contact::LinearParallelBond> groups({"matrix"});
  groups.set_unbonded<contact::Linear>(0, 0, bond);
  groups.set_bonded<contact::LinearParallelBond>(0, 0, bond);
  contact::LinearParams platen;
  platen.effective_modulus = 10e9;
  platen.stiffness_ratio = 1.5;
  platen.friction = 0.1;
  BondedShpbSim sim(std::move(store), std::move(groups), {}, ShpbPlaten(platen, "incident_platen"),
                    ShpbPlaten(platen, "transmitted_platen"));
  sim.install_bonds(0.3 * r);
  return sim;
}

inline shpb::SplitHopkinsonBarParams shpb_setup() {
  shpb::SplitHopkinsonBarParams p;
  p.incident_bar = {210e9, 7850.0, 0.020, 1.0, 1.0};
  p.transmitted_bar = {210e9, 7850.0, 0.020, 0.6, 1.0};
  p.source.pulse = shpb::HalfSinePulse{1.5e-3, 100e-6, 0.0};
  p.specimen_area = 64e-6;
  p.static_strength = 40e6;
  return p;
}

}  // namespace sfrcdem::testing
