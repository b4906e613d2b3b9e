#pragma once
// A damage map of one section across the load axis (docs/measurements.md §5; the study's
// failure pictures, Figs 17 and 21): the slab |axial − z| ≤ thickness/2 is cut into square
// cells; each cell holds the bonds that broke there (the crack log's positions) and the bonds
// still intact (the midpoints of their centres), and its damage is broken / (broken + intact).
// No reference state is needed: every bond that ever existed is either intact or one crack.
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "sfrcdem/core/error.hpp"
#include "sfrcdem/observe/crack_log.hpp"
#include "sfrcdem/observe/specimen_axes.hpp"

namespace sfrcdem::observe {

struct DamageSection {
  std::size_t cells = 0;          ///< cells per side of the square grid
  double half_width = 0.0;        ///< the grid spans [−half_width, half_width]² in the section [m]
  double axial_position = 0.0;    ///< the slab's centre on the axis, from the specimen's middle [m]
  double thickness = 0.0;         ///< [m]
  std::vector<std::uint32_t> intact, broken, broken_itz;  ///< row-major, row = second section axis

  double cell_size() const { return 2.0 * half_width / static_cast<double>(cells); }
  /// Damage of cell (row, column): broken / (broken + intact), NaN where no bond ever was.
  double damage(std::size_t row, std::size_t column) const {
    const std::size_t k = row * cells + column;
    const double all = static_cast<double>(intact.at(k) + broken.at(k));
    return all > 0 ? broken[k] / all : std::numeric_limits<double>::quiet_NaN();
  }
  /// Rows of x_m, y_m (the cell centre in the section basis), intact, broken, broken_itz, damage.
  std::string csv() const {
    std::ostringstream o;
    o.precision(10);
    o << "x_m,y_m,bonds_intact,bonds_broken,bonds_broken_itz,damage\n";
    for (std::size_t r = 0; r < cells; ++r)
      for (std::size_t c = 0; c < cells; ++c) {
        const std::size_t k = r * cells + c;
        const double d = damage(r, c);
        o << -half_width + (c + 0.5) * cell_size() << ',' << -half_width + (r + 0.5) * cell_size() << ',' << intact[k]
          << ',' << broken[k] << ',' << broken_itz[k] << ',';
        if (std::isnan(d)) o << "nan\n";
        else o << d << '\n';
      }
    return o.str();
  }
};

/// The section of `sim` at `axial_position` [m] from the specimen's middle, `thickness` thick,
/// in `cells` × `cells` cells over the specimen's width. `itz_group`: the contact group whose
/// cracks are also counted apart (the ITZ), or −1.
template <class Sim>
DamageSection damage_section(const Sim& sim, const SpecimenAxes& axes, double axial_position, double thickness,
                             std::size_t cells, std::int64_t itz_group = -1) {
  if (!(thickness > 0) || !std::isfinite(thickness)) throw InputError("damage section: thickness must be > 0 and finite");
  if (cells == 0 || cells > 4096) throw InputError("damage section: cells must be in 1 … 4096");
  if (!(axes.radius > 0)) throw InputError("damage section: the specimen axes have no radius");
  DamageSection d;
  d.cells = cells, d.half_width = axes.radius, d.axial_position = axial_position, d.thickness = thickness;
  d.intact.assign(cells * cells, 0), d.broken.assign(cells * cells, 0), d.broken_itz.assign(cells * cells, 0);
  Vec3 e1, e2;
  axes.section_basis(e1, e2);
  // Cell of a point, or −1 outside the slab or the grid.
  auto cell = [&](const Vec3& x) -> std::int64_t {
    if (std::abs(axes.axial_coordinate(x) - axial_position) > 0.5 * thickness) return -1;
    const Vec3 r = x - axes.centre;
    const double u = (r.dot(e1) + d.half_width) / d.cell_size(), v = (r.dot(e2) + d.half_width) / d.cell_size();
    if (!(u >= 0 && v >= 0 && u < static_cast<double>(cells) && v < static_cast<double>(cells))) return -1;
    return static_cast<std::int64_t>(v) * static_cast<std::int64_t>(cells) + static_cast<std::int64_t>(u);
  };
  const core::ParticleStore& p = sim.particles();
  sim.visit_contact_lists([&]<class L>(const auto& list, const auto&) {
    if constexpr (L::bonded)
      for (std::size_t c = 0; c < list.size(); ++c) {
        if (!L::is_bonded(list.state[c])) continue;
        const std::int64_t k = cell(0.5 * (p.position(list.i[c]) + p.position(list.j[c])));
        if (k >= 0) ++d.intact[static_cast<std::size_t>(k)];
      }
  });
  for (const CrackEvent& e : sim.cracks().events()) {
    const std::int64_t k = cell(e.position);
    if (k < 0) continue;
    ++d.broken[static_cast<std::size_t>(k)];
    if (itz_group >= 0 && e.group == static_cast<std::uint64_t>(itz_group)) ++d.broken_itz[static_cast<std::size_t>(k)];
  }
  return d;
}

}  // namespace sfrcdem::observe
