#pragma once
// One event per bond that breaks (docs/model.md §6, PFC's bond_break callback + crack tracking):
// when, where, how, between which phases (so ITZ, matrix, fibre–matrix and fibre cracks are
// told apart by their contact group), and the strain energy released. Counts by group and
// mode are kept as events arrive, so they are available at any time at no cost.
#include <cstdint>
#include <string>
#include <vector>

#include "sfrcdem/contact/bond_geometry.hpp"
#include "sfrcdem/core/vec.hpp"
#include "sfrcdem/detail/raw_bytes.hpp"

namespace sfrcdem::observe {

struct CrackEvent {
  std::uint64_t step = 0;
  double time = 0.0;                    ///< [s]
  contact::BreakMode mode = contact::BreakMode::none;
  std::uint8_t padding[7] = {};  ///< explicit padding, zero: a saved state has the same bytes on every run
  Vec3 position = Vec3::Zero();         ///< contact point x_c [m]
  Vec3 normal = Vec3::UnitZ();          ///< crack-plane normal = contact normal
  double radius = 0.0;                  ///< bond radius R̄ [m] (crack disk of area πR̄²)
  std::uint32_t particle1 = 0, particle2 = 0;
  std::int32_t body1 = -1, body2 = -1;  ///< clump ids, −1 for a free ball
  std::uint16_t phase1 = 0, phase2 = 0;
  std::uint32_t group = 0;              ///< contact group (interface type)
  double sigma = 0.0, tau = 0.0;        ///< peripheral stresses at break [Pa]
  double strength = 0.0;                ///< strength exceeded [Pa]
  double energy = 0.0;                  ///< bond strain energy released [J]
};
static_assert(sizeof(CrackEvent) == sizeof(std::uint64_t) + 6 * sizeof(double) + 2 * sizeof(Vec3) + 8 + 24, "CrackEvent has hidden padding");

/// A CrackEvent read back as bytes (a checkpoint) holds a valid mode.
inline bool checkpoint_valid(const CrackEvent& e) {
  return sfrcdem::detail::enum_bytes_ok(e.mode, contact::BreakMode::softening_exhausted);
}

class CrackLog {
 public:
  void set_groups(std::vector<std::string> names) {
    names_ = std::move(names);
    counts_.assign(names_.size() * kModes, 0);
  }
  void record(const CrackEvent& e) {
    events_.push_back(e);
    if (e.group < names_.size()) ++counts_[e.group * kModes + static_cast<std::size_t>(e.mode)];
  }
  const std::vector<CrackEvent>& events() const { return events_; }
  std::size_t size() const { return events_.size(); }
  /// Cracks of one group (e.g. "matrix-aggregate", the ITZ), all modes or one.
  std::size_t count(std::uint32_t group) const {
    std::size_t n = 0;
    for (std::size_t m = 0; m < kModes; ++m) n += counts_.at(group * kModes + m);
    return n;
  }
  std::size_t count(std::uint32_t group, contact::BreakMode mode) const {
    return counts_.at(group * kModes + static_cast<std::size_t>(mode));
  }
  std::size_t count(const std::string& group_name) const {
    for (std::uint32_t g = 0; g < names_.size(); ++g)
      if (names_[g] == group_name) return count(g);
    return 0;
  }
  const std::vector<std::string>& group_names() const { return names_; }

  template <class Writer>
  void save(Writer& w) const { w.vector(events_), w.vector(counts_); }
  template <class Reader>
  void load(Reader& r) {
    r.vector(events_), r.vector(counts_);
    if (counts_.size() != names_.size() * kModes) r.fail("crack log: its counts do not match the contact groups");
    for (const CrackEvent& e : events_)
      if (e.group >= names_.size()) r.fail("crack log: a crack names a contact group that does not exist");
  }

 private:
  static constexpr std::size_t kModes = 4;  // BreakMode values
  std::vector<std::string> names_;
  std::vector<std::size_t> counts_;
  std::vector<CrackEvent> events_;
};

}  // namespace sfrcdem::observe
