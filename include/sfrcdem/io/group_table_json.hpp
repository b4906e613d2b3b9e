#pragma once
// The contact-group table (core/group_table.hpp) from and to JSON, and the study's table
// (docs/study.md §1 Table 1, §2 Tables 2–3) as a ready-made JSON document.
//
//   {
//     "phases": ["matrix", "aggregate", "fiber"],
//     "groups": [
//       {"phases": ["matrix", "matrix"],
//        "unbonded": {"law": "linear_parallel_bond", "params": {...}},
//        "bonded":   {"law": "linear_parallel_bond", "params": {...}},
//        "comment": "optional, ignored"},
//       ...
//     ],
//     "comment": "optional, ignored"
//   }
//
// A group is an unordered pair of declared phases (["fiber", "matrix"] names the group
// "fiber-matrix"). `unbonded` is required: the law and parameters of contacts that form by
// touching. `bonded` is optional: the law used when bonds are installed (Simulation::install_bond
// and install_bonds); it must be a bonded law. The law is chosen by its `name` among the
// compile-time law set of the table; `params` is read through the law's field table
// (io/json_params.hpp): keys are the parameter names, absent keys keep the defaults, unknown
// keys are rejected, then the law's `validate` checks ranges.
// Every rejected input is an InputError naming its path, e.g.
//   groups[2].bonded.params.bond_tensile_strength must be >= 0, got -1
//   groups[1].unbonded.law: unknown law 'linaer' (this law set has: linear, linear_parallel_bond)
//   groups[3].phases: the pair (fiber, matrix) is already declared by groups[1]
//   groups[0].phases[1]: 'fibre' is not a declared phase (phases: matrix, aggregate, fiber)
// A table need not cover every phase pair; `GroupTable::require_complete()` checks that it does
// and names the first missing pair.
#include <algorithm>
#include <array>
#include <map>
#include <string>
#include <string_view>
#include <tuple>
#include <utility>
#include <vector>

#include "sfrcdem/concepts.hpp"
#include "sfrcdem/core/error.hpp"
#include "sfrcdem/core/group_table.hpp"
#include "sfrcdem/data/calibrated_groups.hpp"
#include "sfrcdem/data/study_groups.hpp"
#include "sfrcdem/io/json_params.hpp"
#include "sfrcdem/sfrc_laws.hpp"

namespace sfrcdem::io {

namespace group_json_detail {

/// An optional "comment" must at least be a string (so a misplaced object is not ignored).
inline void check_comment(const Json& j, const std::string& path) {
  if (const Json* c = find_member(j, "comment")) (void)read_string(*c, key_path(path, "comment"));
}

template <ContactLaw... Laws>
std::string law_names(bool bonded_only) {
  std::string s;
  ((bonded_only && !Laws::bonded ? void() : void(s += (s.empty() ? "" : ", ") + std::string(Laws::name))), ...);
  return s.empty() ? "none" : s;
}

/// Reads {"law": ..., "params": {...}} at `path` and declares it on group (a, b) of `table`.
template <ContactLaw... Laws>
void read_law(core::GroupTable<Laws...>& table, const Json& j, const std::string& path, std::uint16_t a,
              std::uint16_t b, bool bonded) {
  require_keys(j, path, {"law", "params"});
  const Json& law = required_member(j, path, "law");
  if (!law.is_string()) throw InputError(key_path(path, "law") + " must be a string (a law name)");
  const std::string name = law.get<std::string>();
  const Json& params = required_member(j, path, "params");
  const std::string params_path = key_path(path, "params");
  bool found = false;
  (
      [&] {
        if (found || name != Laws::name) return;
        found = true;
        if constexpr (Laws::bonded) {
          const auto p = params_from_json<typename Laws::Params>(params, params_path);
          if (bonded) table.template set_bonded<Laws>(a, b, p);
          else table.template set_unbonded<Laws>(a, b, p);
        } else {
          if (bonded)
            throw InputError(key_path(path, "law") + ": '" + name + "' is not a bonded law (bonded laws of this set: " +
                             law_names<Laws...>(true) + ")");
          table.template set_unbonded<Laws>(a, b, params_from_json<typename Laws::Params>(params, params_path));
        }
      }(),
      ...);
  if (!found)
    throw InputError(key_path(path, "law") + ": unknown law '" + name + "' (this law set has: " + law_names<Laws...>(false) +
                     ")");
}

template <ContactLaw... Laws>
Json law_to_json(const core::GroupTable<Laws...>& table, const core::LawChoice& choice) {
  Json out;
  core::GroupTable<Laws...>::visit_law(choice.law, [&]<std::size_t I>() {
    using L = std::tuple_element_t<I, std::tuple<Laws...>>;
    out = Json{{"law", std::string(L::name)}, {"params", params_to_json(table.template params<I>()[choice.params])}};
  });
  return out;
}

}  // namespace group_json_detail

/// Reads a group table over the compile-time law set `Laws...` (see the top of this file). `root`
/// is where the table sits in the user's file (e.g. "config.groups"): it prefixes every path
/// named in errors ("" = the top of the document).
template <ContactLaw... Laws>
core::GroupTable<Laws...> group_table_from_json(const Json& j, const std::string& root = "") {
  using namespace group_json_detail;
  require_object(j, root.empty() ? std::string("the group table") : root);
  require_keys(j, root, {"phases", "groups", "comment"});
  check_comment(j, root);

  const Json& phases = required_member(j, root, "phases");
  if (!phases.is_array() || phases.empty()) throw InputError(key_path(root, "phases") + " must be a non-empty array of phase names");
  if (phases.size() > 0xFFFF) throw InputError(key_path(root, "phases") + ": at most 65535 phases");
  std::vector<std::string> names;
  for (std::size_t k = 0; k < phases.size(); ++k) {
    const std::string where = index_path(key_path(root, "phases"), k);
    if (!phases[k].is_string() || phases[k].get<std::string>().empty())
      throw InputError(where + " must be a non-empty string (a phase name)");
    const std::string name = phases[k].get<std::string>();
    if (std::find(names.begin(), names.end(), name) != names.end())
      throw InputError(where + ": phase '" + name + "' is declared twice");
    names.push_back(name);
  }
  std::string all;
  for (const std::string& n : names) all += (all.empty() ? "" : ", ") + n;
  auto phase_of = [&](const Json& v, const std::string& where) -> std::uint16_t {
    if (!v.is_string()) throw InputError(where + " must be a string (a phase name)");
    const std::string name = v.get<std::string>();
    const auto it = std::find(names.begin(), names.end(), name);
    if (it == names.end()) throw InputError(where + ": '" + name + "' is not a declared phase (phases: " + all + ")");
    return static_cast<std::uint16_t>(it - names.begin());
  };

  core::GroupTable<Laws...> table(names);
  const Json& groups = required_member(j, root, "groups");
  if (!groups.is_array()) throw InputError(key_path(root, "groups") + " must be an array of contact groups");
  std::map<std::pair<std::uint16_t, std::uint16_t>, std::size_t> declared;  // unordered pair → JSON index
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const std::string path = index_path(key_path(root, "groups"), g);
    const Json& group = groups[g];
    require_keys(group, path, {"phases", "unbonded", "bonded", "comment"});
    check_comment(group, path);
    const Json& pair = required_member(group, path, "phases");
    if (!pair.is_array() || pair.size() != 2)
      throw InputError(path + ".phases must be an array of two phase names, e.g. [\"matrix\", \"fiber\"]");
    const std::uint16_t a = phase_of(pair[0], path + ".phases[0]");
    const std::uint16_t b = phase_of(pair[1], path + ".phases[1]");
    const std::pair<std::uint16_t, std::uint16_t> key{std::min(a, b), std::max(a, b)};
    if (const auto it = declared.find(key); it != declared.end())
      throw InputError(path + ".phases: the pair (" + names[a] + ", " + names[b] + ") is already declared by " + key_path(root, "groups[") +
                       std::to_string(it->second) + "]");
    declared.emplace(key, g);
    read_law(table, required_member(group, path, "unbonded"), path + ".unbonded", a, b, false);
    if (const auto it = group.find("bonded"); it != group.end()) read_law(table, *it, path + ".bonded", a, b, true);
  }
  return table;
}

namespace group_table_detail {
template <class Table>
struct Reader;
template <ContactLaw... Laws>
struct Reader<core::GroupTable<Laws...>> {
  static core::GroupTable<Laws...> read(const Json& j, const std::string& root) {
    return group_table_from_json<Laws...>(j, root);
  }
};
}  // namespace group_table_detail

/// group_table_from_json over the laws of a table type, e.g. group_table_from_json_as<SfrcGroups>(j).
template <class Table>
Table group_table_from_json_as(const Json& j, const std::string& root = "") {
  return group_table_detail::Reader<Table>::read(j, root);
}

/// Writes `table` in the form group_table_from_json reads (every parameter written out).
template <ContactLaw... Laws>
Json group_table_to_json(const core::GroupTable<Laws...>& table) {
  Json groups = Json::array();
  const auto& names = table.phase_names();
  for (const core::GroupEntry& e : table.groups()) {
    Json g;
    g["phases"] = Json::array({names[e.phase_a], names[e.phase_b]});
    if (e.unbonded.valid()) g["unbonded"] = group_json_detail::law_to_json(table, e.unbonded);
    if (e.bonded.valid()) g["bonded"] = group_json_detail::law_to_json(table, e.bonded);
    groups.push_back(std::move(g));
  }
  return Json{{"phases", names}, {"groups", groups}};
}

/// The SFRC study's contact groups (docs/study.md §1 Table 1 for the laws, §2 Tables 2 and 3
/// for the values, in SI units) over the phases matrix, aggregate, fiber. Mapping of the
/// tables' rows to parameter keys (docs/contact_laws.md §7):
///   effective modulus E*            → effective_modulus (linear part; soft-bond springs)
///   damping coefficient             → normal_damping_ratio and shear_damping_ratio
///   stiffness ratio kn/ks           → stiffness_ratio, and bond_stiffness_ratio for a parallel bond
///   bond effective modulus Ē*       → bond_effective_modulus (parallel bond)
///   bond tensile strength, cohesion, friction angle → bond_tensile_strength, bond_cohesion, bond_friction_angle
///   friction coefficient            → friction
///   bond radius multiplier, sb_soft, sb_cut → bond_radius_multiplier, softening_factor,
///                                     softening_tensile_strength_factor
/// Choices the tables leave open (documented in docs/contact_laws.md §7):
///   - matrix–matrix and ITZ: the parallel bond also for unbonded contacts (a never-bonded
///     contact of it is its linear part), with the same values;
///   - fibre–fibre: bonded = the fibre's own bond (Table 2 steel-fibre column); unbonded =
///     contacts between different fibres, linear with friction (Table 3 fibre–fibre column);
///   - fibre–matrix: the soft bond has one set of springs, so bonded contacts take the bond
///     modulus (20 GPa) and never-bonded contacts the table's E* (10 GPa); λ = 2 in both;
///   - aggregate–aggregate is not in the study: linear with friction, the matrix's E*,
///     stiffness ratio, damping and friction (our assumption).
inline Json study_group_table_json() {
  return Json::parse(data::study_groups_json);
}

/// The study's table over the laws it needs (Table 1), from study_group_table_json().
inline SfrcGroups study_group_table() { return group_table_from_json_as<SfrcGroups>(study_group_table_json()); }

/// The calibrated table (data/calibrated_groups.json): the study's laws and phases with the
/// micro-parameters the calibration chain fitted to mortar, concrete and pull-out targets
/// (docs/calibration.md; `calibrate_chain` writes it).
inline Json calibrated_group_table_json() { return Json::parse(data::calibrated_groups_json); }
inline SfrcGroups calibrated_group_table() { return group_table_from_json_as<SfrcGroups>(calibrated_group_table_json()); }

/// A config's group table in JSON form: "calibrated", "study" or a table object (as below).
inline Json named_or_group_table_json(const Json& j, const std::string& path) {
  if (j.is_string()) {
    if (j.get<std::string>() == "study") return study_group_table_json();
    if (j.get<std::string>() == "calibrated") return calibrated_group_table_json();
    throw InputError(path + " must be \"calibrated\", \"study\" or a group table object, got \"" +
                     j.get<std::string>() + "\"");
  }
  if (!j.is_object()) throw InputError(path + " must be \"calibrated\", \"study\" or a group table object");
  return j;
}

/// A config's group table over [Linear, LinearParallelBond, SoftBond]: the string "calibrated"
/// for calibrated_group_table(), "study" for study_group_table() (the tables as printed), or a
/// table object in the form group_table_from_json reads. `path` names the config key in errors.
inline SfrcGroups study_or_group_table(const Json& j, const std::string& path) {
  return group_table_from_json_as<SfrcGroups>(named_or_group_table_json(j, path), j.is_object() ? path : "");
}

}  // namespace sfrcdem::io
