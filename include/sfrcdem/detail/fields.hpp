#pragma once
// A parameter struct lists its fields once (name = JSON key, member, bound, unit), and that
// one table drives validation, JSON reading/writing and error messages, so the three cannot
// drift apart. Parameter structs stay plain aggregates.
#include <string>
#include <string_view>
#include <tuple>

#include "sfrcdem/core/error.hpp"

namespace sfrcdem::detail {

enum class Bound { any, non_negative, positive, unit_interval };

template <class Owner, class T>
struct Field {
  std::string_view name;  ///< JSON key and the name used in error messages
  T Owner::*member;
  Bound bound;
  std::string_view unit;  ///< SI unit, for docs and messages ("-" when dimensionless)
};

template <class Owner, class T>
constexpr Field<Owner, T> field(std::string_view name, T Owner::*member, Bound bound,
                                std::string_view unit) {
  return {name, member, bound, unit};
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
