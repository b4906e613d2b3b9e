#pragma once
// The study's law set, defined once (docs/contact_laws.md): linear contacts with Coulomb
// friction (fibre–fibre, fibre–aggregate, aggregate–aggregate and the unbonded contacts), the
// linear parallel bond (matrix–matrix, ITZ, the links inside a fibre) and the soft bond
// (fibre–matrix). The specimen builder's simulations, the group-table reader, the lab tests and
// the examples all use SfrcLaws / SfrcGroups; a new law for the SFRC model is one more entry here
// (and its header and test).
#include "sfrcdem/contact/linear.hpp"
#include "sfrcdem/contact/linear_parallel_bond.hpp"
#include "sfrcdem/contact/soft_bond.hpp"
#include "sfrcdem/law_set.hpp"

namespace sfrcdem {

using SfrcLaws = ContactLaws<contact::Linear, contact::LinearParallelBond, contact::SoftBond>;
using SfrcGroups = SfrcLaws::Groups;

}  // namespace sfrcdem
