#pragma once
// A pair's place in the neighbour list (an index into its pair arrays), and the value for a
// pair that has none. In core because the contact lists keep each contact's slot while the
// neighbour list (neighbor/verlet_list.hpp) hands the slots out.
#include <cstdint>
#include <limits>

namespace sfrcdem::core {

inline constexpr std::uint32_t kNoSlot = std::numeric_limits<std::uint32_t>::max();

}  // namespace sfrcdem::core
