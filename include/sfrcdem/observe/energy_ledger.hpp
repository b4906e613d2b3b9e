#pragma once
// The energy ledger (docs/model.md §5): state terms (kinetic, strain) and accumulated terms
// (slip, dashpot, softening, broken bonds, local damping, boundary and body work), with the
// contact terms split by contact group and the kinetic energy by phase. The balance
//   E_body + E_boundary + E_0 = E_kin + E_strain + E_slip + E_dashpot + E_soft + E_broken + E_damp
// is what tests check; `residual()` is its left minus right side.
#include <string>
#include <vector>

#include "sfrcdem/contact/contact_geometry.hpp"

namespace sfrcdem::observe {

struct GroupEnergy {
  std::string name;             ///< "matrix-fiber", or a wall's name
  double strain = 0.0;          ///< [J], state: springs and bonds
  double bond_strain = 0.0;     ///< [J], the part of `strain` held by intact bonds
  contact::EnergyTally dissipated;  ///< accumulated [J]
};

struct EnergyReport {
  double kinetic = 0.0;          ///< ½mv² + ½Iω², real masses [J]
  double strain = 0.0;           ///< springs and bonds [J]
  double bond_strain = 0.0;      ///< the part of `strain` held by intact bonds (PFC's pbstrain) [J]
  double slip = 0.0, dashpot = 0.0, softening = 0.0, broken = 0.0;  ///< [J]
  double transition = 0.0;       ///< contact start/end mismatch, O(dt) (EnergyTally::transition) [J]
  double local_damping = 0.0;    ///< [J]
  double boundary_work = 0.0;    ///< by walls and imposed particle motion on the particles [J]
  double body_work = 0.0;        ///< by body forces (gravity) [J]
  double initial = 0.0;          ///< kinetic + strain when the ledger started [J]
  std::vector<GroupEnergy> groups;
  std::vector<double> kinetic_by_phase;  ///< [J], indexed by phase id

  double dissipated() const { return slip + dashpot + softening + broken + transition + local_damping; }
  double input() const { return initial + boundary_work + body_work; }
  double residual() const { return input() - (kinetic + strain + dissipated()); }
};

}  // namespace sfrcdem::observe
