#pragma once
// The runtime table of contact groups. A group is an unordered pair of phases; it names the
// law (one of the compile-time set) and the parameters for new unbonded contacts between the
// two phases, and optionally a bonded law and parameters used when bonds are installed.
// Energies are tallied per group. A phase pair with no group is an error at set-up, which
// names the pair.
#include <cstdint>
#include <string>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include "sfrcdem/core/error.hpp"

namespace sfrcdem::core {

/// Index of type L in the pack Ls (compile-time).
template <class L, class... Ls>
constexpr std::size_t law_index() {
  constexpr bool match[] = {std::is_same_v<L, Ls>...};
  for (std::size_t i = 0; i < sizeof...(Ls); ++i)
    if (match[i]) return i;
  return sizeof...(Ls);
}

inline constexpr std::uint8_t kNoLaw = 0xFF;

struct LawChoice {
  std::uint8_t law = kNoLaw;  ///< index in the law set
  std::uint32_t params = 0;   ///< index in that law's parameter array
  bool valid() const { return law != kNoLaw; }
};

struct GroupEntry {
  std::string name;
  std::uint16_t phase_a = 0, phase_b = 0;
  LawChoice unbonded, bonded;
};

/// `Laws` are ContactLaws (concepts.hpp), checked where a law set is named (ContactLaws,
/// Simulation), so core stays below the contact laws.
template <class... Laws>
class GroupTable {
 public:
  static constexpr std::size_t law_count = sizeof...(Laws);

  /// The library's one runtime → compile-time law dispatch: calls f.template operator()<I>()
  /// with I the law index `law` (a LawChoice::law); nothing for an index outside the set.
  template <class F>
  static void visit_law(std::size_t law, F&& f) {
    [&]<std::size_t... I>(std::index_sequence<I...>) {
      ((I == law ? static_cast<void>(f.template operator()<I>()) : static_cast<void>(0)), ...);
    }(std::index_sequence_for<Laws...>{});
  }

  GroupTable() = default;
  explicit GroupTable(std::vector<std::string> phase_names) : phase_names_(std::move(phase_names)) {
    group_of_pair_.assign(phase_names_.size() * phase_names_.size(), -1);
  }

  std::size_t phase_count() const { return phase_names_.size(); }
  const std::vector<std::string>& phase_names() const { return phase_names_; }
  std::uint16_t phase(const std::string& name) const {
    for (std::size_t i = 0; i < phase_names_.size(); ++i)
      if (phase_names_[i] == name) return static_cast<std::uint16_t>(i);
    throw InputError("unknown phase '" + name + "'");
  }

  /// Declares group (a, b) with the law L for unbonded contacts.
  template <class L>
  std::size_t set_unbonded(std::uint16_t a, std::uint16_t b, const typename L::Params& params) {
    check_phases(a, b);
    params.validate("groups." + pair_name(a, b) + ".unbonded." + std::string(L::name) + ".");
    const std::size_t g = ensure_group(a, b);
    groups_[g].unbonded = add_params<L>(params);
    return g;
  }
  /// Declares the bonded law of group (a, b), used by bond installation.
  template <class L>
  std::size_t set_bonded(std::uint16_t a, std::uint16_t b, const typename L::Params& params) {
    check_phases(a, b);
    params.validate("groups." + pair_name(a, b) + ".bonded." + std::string(L::name) + ".");
    const std::size_t g = ensure_group(a, b);
    groups_[g].bonded = add_params<L>(params);
    return g;
  }

  /// Group of a phase pair; throws naming the pair if none was declared.
  std::uint32_t group(std::uint16_t a, std::uint16_t b) const {
    if (a >= phase_count() || b >= phase_count())
      throw InputError("phase id " + std::to_string(std::max(a, b)) + " is not in the group table");
    const int g = group_of_pair_[a * phase_count() + b];
    if (g < 0)
      throw InputError("no contact group for phase pair (" + phase_names_[a] + ", " + phase_names_[b] +
                       "): add it to the group table");
    return static_cast<std::uint32_t>(g);
  }
  /// Law for a new unbonded contact between phases a and b.
  LawChoice unbonded(std::uint16_t a, std::uint16_t b) const {
    const GroupEntry& e = groups_[group(a, b)];
    if (!e.unbonded.valid())
      throw InputError("contact group " + e.name + " has no law for unbonded contacts");
    return e.unbonded;
  }

  const std::vector<GroupEntry>& groups() const { return groups_; }
  template <std::size_t I>
  const auto& params() const { return std::get<I>(params_); }

  /// Checks that every phase pair has a group (a specimen needs all of them).
  void require_complete() const {
    for (std::uint16_t a = 0; a < phase_count(); ++a)
      for (std::uint16_t b = a; b < phase_count(); ++b) (void)unbonded(a, b);
  }

 private:
  void check_phases(std::uint16_t a, std::uint16_t b) const {
    if (a >= phase_count() || b >= phase_count())
      throw InputError("phase id " + std::to_string(std::max(a, b)) + " is not in the group table");
  }
  std::string pair_name(std::uint16_t a, std::uint16_t b) const { return phase_names_[a] + "-" + phase_names_[b]; }

  std::size_t ensure_group(std::uint16_t a, std::uint16_t b) {
    int& g = group_of_pair_[a * phase_count() + b];
    if (g < 0) {
      g = static_cast<int>(groups_.size());
      group_of_pair_[b * phase_count() + a] = g;
      groups_.push_back({pair_name(a, b), a, b, {}, {}});
    }
    return static_cast<std::size_t>(g);
  }

  template <class L>
  LawChoice add_params(const typename L::Params& params) {
    constexpr std::size_t I = law_index<L, Laws...>();
    static_assert(I < law_count, "law is not in this simulation's law set");
    auto& list = std::get<I>(params_);
    list.push_back(params);
    return {static_cast<std::uint8_t>(I), static_cast<std::uint32_t>(list.size() - 1)};
  }

  std::vector<std::string> phase_names_;
  std::vector<int> group_of_pair_;
  std::vector<GroupEntry> groups_;
  std::tuple<std::vector<typename Laws::Params>...> params_;
};

}  // namespace sfrcdem::core
