#pragma once
// What the two bonded laws (linear_parallel_bond.hpp, soft_bond.hpp) share: the bond cross
// section, the bond status codes, the break record the engine reads, and the peripheral
// stresses and Mohr–Coulomb shear strength (docs/model.md §2.2, §2.5, §2.7, §6).
//
// Cross section (3D), fixed when the bond is installed:
//   R̄ = λ·min(R1, R2) (ball–ball), R̄ = λ·R1 (ball–wall);  A = π R̄²,  I = π R̄⁴/4,  J = 2I
// Peripheral stresses (tension positive), from the bond force F̄ = F̄n·n + F̄s on piece 2
// (F̄n compressive positive) and the bond moment M̄ = M̄t·n + M̄b:
//   σ̄ = −F̄n/A + β·|M̄b|·R̄/I        τ̄ = |F̄s|/A + β·|M̄t|·R̄/J        σ_avg = −F̄n/A
// Shear strength (PFC 5+ Mohr–Coulomb with the tensile cap of the Itasca source):
//   τ̄c = c − σ_avg·tan φ   if σ_avg ≤ σc,   else c − σc·tan φ
// The shear strength uses the average normal stress, not σ̄: bending does not weaken a bond in
// shear, compression strengthens it, tension weakens it.
#include <algorithm>
#include <cmath>
#include <limits>
#include <cstdint>
#include <numbers>
#include <utility>

#include "sfrcdem/contact/contact_geometry.hpp"
#include "sfrcdem/detail/raw_bytes.hpp"

namespace sfrcdem::contact {

/// R̄, A, I, J of a bond's circular cross section.
struct SectionProperties {
  double radius = 0.0;   ///< R̄ [m]
  double area = 0.0;     ///< A = πR̄² [m²]
  double inertia = 0.0;  ///< I = AR̄²/4 [m⁴], about an in-plane axis
  double polar = 0.0;    ///< J = 2I [m⁴], about the normal
};

/// A bond's section as its state stores it: R̄ alone (8 bytes, not 32: the bond states are the
/// largest arrays of a bonded run); A, I and J follow from it, computed the same way every time.
struct BondSection {
  double radius = 0.0;  ///< R̄ [m]

  /// The section of a bond with radius multiplier λ between the pieces of `g`. A wall has an
  /// infinite radius, so min(R1, R2) is R1 there, as docs/model.md §2.2 asks.
  static BondSection of(double radius_multiplier, const ContactGeometry& g) {
    return {radius_multiplier * g.min_radius()};
  }
  SectionProperties properties() const {
    const double r2 = radius * radius;
    SectionProperties b;
    b.radius = radius;
    b.area = std::numbers::pi * r2;
    b.inertia = 0.25 * b.area * r2;
    b.polar = 2.0 * b.inertia;
    return b;
  }
  double area() const { return properties().area; }
  double inertia() const { return properties().inertia; }
  double polar() const { return properties().polar; }
};

/// Bond status. The first four are PFC's `pb_state` codes; the soft bond adds two.
enum class BondStatus : std::uint8_t {
  never_bonded = 0,     ///< an unbonded contact of a bonded law (PFC pb_state 0)
  broken_tension = 1,   ///< broke in tension (pb_state 1)
  broken_shear = 2,     ///< broke in shear (pb_state 2)
  bonded = 3,           ///< intact bond (pb_state 3)
  softening = 4,        ///< soft bond past its tensile strength, still carrying load
  broken_softening = 5  ///< soft bond removed at the end of its softening branch
};

/// How a bond is installed on a contact whose linear part may already be compressed (the
/// overlaps a packing leaves behind). docs/contact_laws.md §"Installing bonds".
enum class BondInstall : std::uint8_t {
  /// PFC's `bond` command: the bond starts at zero force, the linear part keeps carrying k_n·δ
  /// of the overlap it already has, so a packing's contact forces stay locked into the specimen.
  bond_only = 0,
  /// The whole contact starts at zero force: the linear part takes the installed overlap as its
  /// reference (it is switched to incremental normal update from zero, PFC lin_mode 1, which
  /// the soft bond does by itself); the unbonded contacts the first step finds start at rest
  /// the same way (ContactLaw::start_at_rest), so the specimen carries no locked-in stress.
  stress_free = 1
};

/// What the engine hands a bonded law when it installs a bond: the mode, and a key that is a
/// fixed function of the run's bond seed and the two particle indices (Simulation::
/// install_bond), from which a law draws whatever per-bond random values it needs (strength
/// scatter, linear_parallel_bond.hpp). The key does not depend on the order the bonds are
/// installed in or on the thread count, so the same specimen and seed give the same bonds.
struct BondInstallation {
  BondInstall how = BondInstall::bond_only;
  std::uint64_t key = 0;
  constexpr BondInstallation() = default;
  constexpr BondInstallation(BondInstall mode, std::uint64_t pair_key = 0) : how(mode), key(pair_key) {}  // NOLINT
};

namespace bond_detail {
/// SplitMix64 finaliser (Steele, Lea & Flood 2014): a bijective mix of 64 bits.
constexpr std::uint64_t mix64(std::uint64_t z) {
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}
}  // namespace bond_detail

/// Key of the bond between particles a and b for a run seeded `seed`; symmetric in a and b.
constexpr std::uint64_t bond_key(std::uint64_t seed, std::uint64_t a, std::uint64_t b) {
  if (a > b) std::swap(a, b);
  return bond_detail::mix64(bond_detail::mix64(seed) ^ bond_detail::mix64((a << 32) ^ b ^ 0xD1B54A32D192ED03ull));
}

/// A standard normal variate truncated to [−2, 2] (resampled outside), drawn from `key` and a
/// per-quantity `stream`: Box–Muller on two uniforms of the mixed key, counter-advanced until the
/// draw falls inside, so it is a pure function of (key, stream).
inline double truncated_normal(std::uint64_t key, std::uint64_t stream) {
  std::uint64_t z = bond_detail::mix64(key ^ bond_detail::mix64(stream + 0x632BE59BD9B4E019ull));
  for (;;) {
    const std::uint64_t u1 = bond_detail::mix64(z), u2 = bond_detail::mix64(z + 1);
    z += 2;
    const double a = (static_cast<double>(u1 >> 11) + 0.5) * 0x1.0p-53;  // (0, 1)
    const double b = static_cast<double>(u2 >> 11) * 0x1.0p-53;
    const double x = std::sqrt(-2.0 * std::log(a)) * std::cos(2.0 * std::numbers::pi * b);
    if (x >= -2.0 && x <= 2.0) return x;
  }
}

/// Why a bond was removed. `tension` and `softening_exhausted` are both tensile cracks (PFC
/// reports mode 1 for both); the distinction tells a brittle break from a ductile one.
enum class BreakMode : std::uint8_t { none = 0, tension = 1, shear = 2, softening_exhausted = 3 };

/// True for the modes PFC's crack tracking puts in its tension set.
constexpr bool is_tensile(BreakMode m) { return m == BreakMode::tension || m == BreakMode::softening_exhausted; }

/// What `force` records on the step a bond breaks (docs/model.md §6: the arguments of PFC's
/// `bond_break` event), in a record the caller passes: it lives one step, so the contact's
/// state does not carry it. Position, normal and bodies are the engine's; the radius is in the state.
struct BondBreak {
  bool pending = false;               ///< set by force() on the break step
  BreakMode mode = BreakMode::none;
  std::uint8_t padding[6] = {};  ///< explicit padding, zero: a saved state has the same bytes on every run
  double sigma = 0.0;     ///< σ̄ [Pa], peripheral normal stress at break, tension positive
  double tau = 0.0;       ///< τ̄ [Pa], peripheral shear stress at break
  double strength = 0.0;  ///< the strength exceeded [Pa]: σc (tension), τ̄c (shear), γσc (softening)
  double energy = 0.0;    ///< bond strain energy released [J], updated values of the break step
};
static_assert(sizeof(BondBreak) == 8 + 4 * sizeof(double), "BondBreak has hidden padding");

/// A BondBreak read back as bytes (a checkpoint) holds a valid flag and mode.
inline bool checkpoint_valid(const BondBreak& b) {
  return sfrcdem::detail::bool_bytes_ok(b.pending) && sfrcdem::detail::enum_bytes_ok(b.mode, BreakMode::softening_exhausted);
}
/// A BondStatus read back as bytes is one of the six.
inline bool checkpoint_valid(const BondStatus& s) { return sfrcdem::detail::enum_bytes_ok(s, BondStatus::broken_softening); }

/// The stresses a bond reports (PFC pb_sigma, pb_tau, pb_shear / sb_sigma, sb_tau, sb_shear).
struct BondStresses {
  double sigma = 0.0;           ///< σ̄ [Pa], tension positive
  double tau = 0.0;             ///< τ̄ [Pa]
  double average_normal = 0.0;  ///< σ_avg = −F̄n/A [Pa], tension positive
  double shear_strength = 0.0;  ///< τ̄c [Pa]
};

/// Strengths of a bond, in the form the checks use.
struct BondStrength {
  double tensile = 0.0;   ///< σc [Pa]
  double cohesion = 0.0;  ///< c [Pa]
  double tan_phi = 0.0;   ///< tan φ [-]

  static BondStrength of(double tensile_strength, double cohesion, double friction_angle_degrees) {
    return {tensile_strength, cohesion, tan_of_degrees(friction_angle_degrees)};
  }
  /// tan φ for φ in degrees. Every bond of a group has the same φ and the force loop visits a
  /// law's contacts in one pass, so the last angle is remembered (per thread): the same value
  /// as std::tan, without a libm call per bond and step (6 % of W2 in the profile).
  static double tan_of_degrees(double degrees) {
    thread_local double last_degrees = std::numeric_limits<double>::quiet_NaN();
    thread_local double last_tan = 0.0;
    if (degrees != last_degrees) {
      last_tan = std::tan(degrees * std::numbers::pi / 180.0);
      last_degrees = degrees;
    }
    return last_tan;
  }
  /// τ̄c(σ_avg) with the cap at σc (docs/model.md §2.5).
  double shear_strength(double average_normal) const {
    return cohesion - tan_phi * std::min(average_normal, tensile);
  }
};

/// σ̄, τ̄, σ_avg and τ̄c of a bond carrying (normal_force, shear_force, twisting_moment,
/// bending_moment); β is the moment-contribution factor.
inline BondStresses bond_stresses(const SectionProperties& b, const BondStrength& strength, double beta,
                                  double normal_force, const Vec3& shear_force, double twisting_moment,
                                  const Vec3& bending_moment) {
  BondStresses s;
  // Two divisions instead of four (J = 2I): this runs for every bond on every step.
  const double inv_area = 1.0 / b.area, lever_bending = beta * b.radius / b.inertia;
  s.average_normal = -normal_force * inv_area;
  s.sigma = s.average_normal + bending_moment.norm() * lever_bending;
  s.tau = shear_force.norm() * inv_area + std::abs(twisting_moment) * (0.5 * lever_bending);
  s.shear_strength = strength.shear_strength(s.average_normal);
  return s;
}

namespace bond_detail {
/// τ̄ > τ̄c on squares (bond_shear_passed), from 1/A, βR̄/I and σ_avg already at hand.
inline bool shear_passed(double inv_area, double lever_bending, const BondStrength& strength, double average_normal,
                         const Vec3& shear_force, double twisting_moment) {
  const double e = strength.shear_strength(average_normal) - std::abs(twisting_moment) * (0.5 * lever_bending);
  return e < 0.0 || shear_force.squaredNorm() * (inv_area * inv_area) > e * e;
}
}  // namespace bond_detail

/// Whether τ̄ = |F̄s|/A + |M̄t|·βR̄/J passes τ̄c(σ_avg): the comparison of bond_stresses' τ̄ with
/// its τ̄c, made on squares. τ̄ > τ̄c ⇔ |F̄s|/A > e with e = τ̄c − |M̄t|·βR̄/J, i.e. e < 0 or
/// |F̄s|²/A² > e²: no square root for the bonds that hold (all but a few each step). The roots
/// head the bond kernel's longest dependency chain (docs/performance.md §9); the decision is
/// the same but for round-off at the limit itself.
inline bool bond_shear_passed(const SectionProperties& b, const BondStrength& strength, double beta, double normal_force,
                              const Vec3& shear_force, double twisting_moment) {
  const double inv_area = 1.0 / b.area, lever_bending = beta * b.radius / b.inertia;
  return bond_detail::shear_passed(inv_area, lever_bending, strength, -normal_force * inv_area, shear_force,
                                   twisting_moment);
}

/// The limit a parallel bond's loads pass, tension first (a bond over both is a tension
/// crack): bond_stresses' σ̄ > σc, else τ̄ > τ̄c, on squares as bond_shear_passed.
/// σ̄ = σ_avg + |M̄b|·βR̄/I > σc ⇔ |M̄b|·βR̄/I > d with d = σc − σ_avg, i.e. d < 0 or |M̄b|²(βR̄/I)² > d².
inline BreakMode bond_limit_passed(const SectionProperties& b, const BondStrength& strength, double beta,
                                   double normal_force, const Vec3& shear_force, double twisting_moment,
                                   const Vec3& bending_moment) {
  const double inv_area = 1.0 / b.area, lever_bending = beta * b.radius / b.inertia;
  const double average_normal = -normal_force * inv_area, d = strength.tensile - average_normal;
  if (d < 0.0 || bending_moment.squaredNorm() * (lever_bending * lever_bending) > d * d) return BreakMode::tension;
  if (bond_detail::shear_passed(inv_area, lever_bending, strength, average_normal, shear_force, twisting_moment))
    return BreakMode::shear;
  return BreakMode::none;
}

namespace bond_detail {
/// ½·x²/k, or 0 for a spring of zero stiffness (which then carries nothing).
inline double spring_energy(double x2, double k) { return k > 0.0 ? 0.5 * x2 / k : 0.0; }
}  // namespace bond_detail

}  // namespace sfrcdem::contact
