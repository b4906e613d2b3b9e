#pragma once
// The parallel-bond parameters of a named contact group of an SFRC group table (law 1 of
// SfrcLaws): its bonded set, or its unbonded set where the group's unbonded law is the parallel
// bond too (matrix–matrix).
#include <stdexcept>
#include <string>

#include "sfrcdem/specimen/specimen.hpp"

namespace sfrcdem::testing {

inline const contact::LinearParallelBondParams& bonded_lpb(const specimen::SpecimenGroups& t, const std::string& group) {
  for (const core::GroupEntry& g : t.groups())
    if (g.name == group) return t.params<1>()[g.bonded.params];
  throw std::runtime_error("no group " + group);
}
inline const contact::LinearParallelBondParams& unbonded_lpb(const specimen::SpecimenGroups& t, const std::string& group) {
  for (const core::GroupEntry& g : t.groups())
    if (g.name == group) return t.params<1>()[g.unbonded.params];
  throw std::runtime_error("no group " + group);
}

}  // namespace sfrcdem::testing
