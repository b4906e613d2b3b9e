#pragma once
// A parameter struct lists its fields once (name = JSON key, member, bound, unit), and that
// one table drives validation, JSON reading/writing and error messages, so the three cannot
// drift apart. Parameter structs stay plain aggregates.
#include <cstdint>
#include <string>
#include <string_view>
#include <tuple>
#include <type_traits>

#include "sfrcdem/core/error.hpp"

namespace sfrcdem::detail {

enum class Bound { any, non_negative, positive, unit_interval };

/// What a contact-law field is to the calibration (lab/calibration.hpp), which scales fields by
/// role, never by name: moduli and stiffnesses by the modulus factor, strengths by the strength
/// factor, and κ = kn/ks set (with ks = kn/κ where the stiffnesses are given directly).
enum class Role : std::uint8_t { none, effective_modulus, normal_stiffness, shear_stiffness, stiffness_ratio, strength };
/// Which stiffness set a field belongs to: the contact's own (the linear part) or the bond's
/// (a parallel bond has both; κ is set within one set).
enum class Part : std::uint8_t { contact, bond };

template <class Owner, class T>
struct Field {
  std::string_view name;  ///< JSON key and the name used in error messages
  T Owner::*member;
  Bound bound;
  std::string_view unit;  ///< SI unit, for docs and messages ("-" when dimensionless)
  Role role = Role::none;
  Part part = Part::contact;
};

template <class Owner, class T>
constexpr Field<Owner, T> field(std::string_view name, T Owner::*member, Bound bound, std::string_view unit,
                                Role role = Role::none, Part part = Part::contact) {
  return {name, member, bound, unit, role, part};
}

/// Calls f(field, value) for every field of `p` (value a reference into p).
template <class P, class F>
void for_each_field(P& p, F&& f) {
  std::apply([&](const auto&... fd) { (f(fd, p.*(fd.member)), ...); }, std::remove_cvref_t<P>::fields());
}

inline void check_bound(std::string_view context, std::string_view name, Bound bound, double v) {
  const std::string where = std::string(context) + std::string(name);
  switch (bound) {
    case Bound::any: require_finite(where, v); break;
    case Bound::non_negative: require_non_negative(where, v); break;
    case Bound::positive: require_positive(where, v); break;
    case Bound::unit_interval: require(std::isfinite(v) && v >= 0 && v <= 1, where, "in [0, 1]", v); break;
  }
}

/// Checks every field of `p` against its bound; `context` prefixes the field name
/// ("groups.matrix-matrix.linear.").
template <class P>
void check_fields(const P& p, std::string_view context) {
  std::apply([&](const auto&... f) { (check_bound(context, f.name, f.bound, static_cast<double>(p.*(f.member))), ...); },
             P::fields());
}

}  // namespace sfrcdem::detail
