// Every policy satisfies its concept, and a broken one does not (a missing or misspelt hook, a
// missing trait); the traits are read by value.
#include <doctest/doctest.h>

#include <algorithm>
#include <cstddef>
#include <set>
#include <string_view>
#include <vector>

#include <sfrcdem/sfrcdem.hpp>

using namespace sfrcdem;
using Store = core::ParticleStore;

static_assert(ContactLaw<contact::Linear>);
static_assert(BondedContactLaw<contact::LinearParallelBond>);
static_assert(BondedContactLaw<contact::SoftBond>);
static_assert(!BondedContactLaw<contact::Linear>);
static_assert(Integrator<integrator::VelocityVerlet, Store>);
static_assert(Integrator<integrator::CentralDifference, Store>);
static_assert(Boundary<boundary::Gravity, Store>);
static_assert(Boundary<boundary::PointLoads, Store>);
static_assert(Boundary<boundary::PlaneWall<contact::Linear>, Store>);
static_assert(Boundary<boundary::CylinderWall<contact::Linear>, Store>);
static_assert(ContactBoundary<boundary::PlaneWall<contact::Linear>>);

namespace {
struct LawWithoutForce {  // misses force()
  static constexpr std::string_view name = "broken";
  static constexpr bool bonded = false;
  using Params = contact::LinearParams;
  using State = contact::LinearState;
  static void initialize(const Params&, const contact::ContactGeometry&, State&) {}
  static bool keeps_contact(const Params&, const contact::ContactGeometry&, const State&) { return true; }
  static double strain_energy(const Params&, const State&) { return 0; }
  static contact::ContactStiffness stiffness(const Params&, const State&) { return {}; }
};
struct IntegratorWithoutPostForce {
  static constexpr bool synchronized_velocities = true;
  void pre_force(Store&, double) {}
  double dissipated_energy() const { return 0; }
  double constraint_work() const { return 0; }
};
struct BoundaryWithoutWork {
  void apply(Store&, double, double) {}
};

/// The Boundary hooks every test boundary below shares; each adds the traits and the
/// neighbour-rebuild hook itself, so that one of them can get exactly one thing wrong.
struct HooksButThreadCount {
  void prime(Store&, double) {}
  void apply(Store&, double, double) {}
  double work() const { return 0.0; }
  void add_stiffness(const Store&, std::vector<double>&, std::vector<double>&) const {}
  template <class W>
  void save(W&) const {}
  template <class R>
  void load(R&) {}
  std::size_t bytes() const { return 0; }
};
struct CommonHooks : HooksButThreadCount {
  void set_threads(int) {}
};
/// A complete boundary without contacts.
struct QuietBoundary : CommonHooks {
  static constexpr bool is_body_force = false;
  static constexpr bool has_contacts = false;
  void on_neighbor_rebuild(const Store&, double) {}
};
/// The misspelling that used to compile and silently stop the wall-contact refresh.
struct MisspeltRebuildHookAlone : CommonHooks {
  static constexpr bool is_body_force = false;
  static constexpr bool has_contacts = false;
  void on_neighbour_rebuild(const Store&, double) {}  // sic
};
/// Without the is_body_force trait the ledger could not book its work.
struct NoBodyForceTrait : CommonHooks {
  static constexpr bool has_contacts = false;
  void on_neighbor_rebuild(const Store&, double) {}
};
/// Says it has contacts but cannot report their energy.
struct ContactsWithoutTally : QuietBoundary {
  static constexpr bool has_contacts = true;
  std::string_view name() const { return "w"; }
  double strain_energy() const { return 0.0; }
};
/// Reports its contacts' energy but cannot check, after a checkpoint is read, that they name
/// particles that exist.
struct ContactsWithoutLoadCheck : ContactsWithoutTally {
  contact::EnergyTally tally() const { return {}; }
};
/// The same with the check: a boundary with contacts.
struct ContactsWithLoadCheck : ContactsWithoutLoadCheck {
  void check_loaded(std::size_t, io::BinaryReader&) const {}
};

/// Every hook but set_threads: the engine could not hand it the run's thread count.
struct WithoutThreadHook : HooksButThreadCount {
  static constexpr bool is_body_force = false;
  static constexpr bool has_contacts = false;
  void on_neighbor_rebuild(const Store&, double) {}
};

/// Velocity Verlet without the clears_forces trait.
struct VerletWithoutTrait {
  static constexpr bool synchronized_velocities = true;
  integrator::VelocityVerlet inner;
  void start(Store& p, double dt) { inner.start(p, dt); }
  void set_threads(int n) { inner.set_threads(n); }
  void pre_force(Store& p, double dt) { inner.pre_force(p, dt); }
  void post_force(Store& p, double dt) { inner.post_force(p, dt); }
  double max_speed_squared() const { return inner.max_speed_squared(); }
  double dissipated_energy() const { return 0; }
  double constraint_work() const { return 0; }
  template <class W>
  void save(W& w) const { inner.save(w); }
  template <class R>
  void load(R& r) { inner.load(r); }
};

/// The linear law without its reference-gap hook.
struct LinearWithoutReferenceGap {
  static constexpr std::string_view name = "no_gap";
  static constexpr bool bonded = false;
  using Params = contact::LinearParams;
  using State = contact::LinearState;
  static void initialize(const Params& p, const contact::ContactGeometry& g, State& s) { contact::Linear::initialize(p, g, s); }
  static contact::ContactForce force(const Params& p, const contact::ContactGeometry& g, State& s, double dt,
                                     contact::EnergyTally& t) {
    return contact::Linear::force(p, g, s, dt, t);
  }
  static bool keeps_contact(const Params& p, const contact::ContactGeometry& g, const State& s) {
    return contact::Linear::keeps_contact(p, g, s);
  }
  static void release(const Params& p, const contact::ContactGeometry& g, const State& s, contact::EnergyTally& t) {
    contact::Linear::release(p, g, s, t);
  }
  static double strain_energy(const Params& p, const State& s) { return contact::Linear::strain_energy(p, s); }
  static contact::ContactStiffness stiffness(const Params& p, const State& s) { return contact::Linear::stiffness(p, s); }
  static contact::ContactForce elastic_force(const Params& p, const State& s) { return contact::Linear::elastic_force(p, s); }
  static void start_at_rest(const Params& p, const contact::ContactGeometry& g, State& s) {
    contact::Linear::start_at_rest(p, g, s);
  }
};
struct LinearWithReferenceGap : LinearWithoutReferenceGap {
  static double reference_gap(const Params& p) { return p.reference_gap; }
};

/// A parallel bond whose force keeps no break record (only the plain law's force, which hides
/// the base's record-taking one): the engine could not log its cracks.
struct BondWithoutBreakRecord : contact::LinearParallelBond {
  static contact::ContactForce force(const Params& p, const contact::ContactGeometry& g, State& s, double dt,
                                     contact::EnergyTally& t) {
    return contact::LinearParallelBond::force(p, g, s, dt, t);
  }
};
/// A parallel bond that does not say how much of its strain energy the bond holds: the ledger
/// could not report bond strain energy.
struct BondWithoutBondStrain : contact::LinearParallelBond {
  static double bond_strain_energy(const Params&, const State&) = delete;
};
}  // namespace

static_assert(!ContactLaw<LawWithoutForce>);
static_assert(!Integrator<IntegratorWithoutPostForce, Store>);
static_assert(!Boundary<BoundaryWithoutWork, Store>);
static_assert(Boundary<QuietBoundary, Store>);
static_assert(!Boundary<MisspeltRebuildHookAlone, Store>);
static_assert(!Boundary<ContactsWithoutTally, Store>);
static_assert(!Boundary<ContactsWithoutLoadCheck, Store>);
static_assert(Boundary<ContactsWithLoadCheck, Store>);
static_assert(!Boundary<NoBodyForceTrait, Store>);
static_assert(!Boundary<WithoutThreadHook, Store>);
static_assert(!Integrator<VerletWithoutTrait, Store>);
static_assert(!ContactLaw<LinearWithoutReferenceGap>);
static_assert(ContactLaw<LinearWithReferenceGap>);
static_assert(ContactLaw<BondWithoutBreakRecord> && !BondedContactLaw<BondWithoutBreakRecord>);
static_assert(!BondedContactLaw<BondWithoutBondStrain>);


namespace {
/// Velocity Verlet whose pre_force leaves the forces as they were (so clears_forces = false):
/// the engine must then clear them itself.
struct NonClearingVerlet {
  static constexpr bool synchronized_velocities = true;
  static constexpr bool clears_forces = false;
  integrator::VelocityVerlet inner;
  void start(Store& p, double dt) { inner.start(p, dt); }
  void set_threads(int n) { inner.set_threads(n); }
  void pre_force(Store& p, double dt) {
    const std::vector<double> fx(p.fx.begin(), p.fx.end()), fy(p.fy.begin(), p.fy.end()),
        fz(p.fz.begin(), p.fz.end());
    inner.pre_force(p, dt);
    std::copy(fx.begin(), fx.end(), p.fx.begin());
    std::copy(fy.begin(), fy.end(), p.fy.begin());
    std::copy(fz.begin(), fz.end(), p.fz.begin());
  }
  void post_force(Store& p, double dt) { inner.post_force(p, dt); }
  double max_speed_squared() const { return inner.max_speed_squared(); }
  double dissipated_energy() const { return inner.dissipated_energy(); }
  double constraint_work() const { return inner.constraint_work(); }
  template <class W>
  void save(W& w) const { inner.save(w); }
  template <class R>
  void load(R& r) { inner.load(r); }
};

/// A boundary with the energy hooks of a contact boundary but has_contacts = `Listed`.
template <bool Listed>
struct NamedQuietBoundary : QuietBoundary {
  static constexpr bool has_contacts = Listed;
  std::string_view name() const { return "named"; }
  contact::EnergyTally tally() const { return {}; }
  double strain_energy() const { return 0.0; }
  void check_loaded(std::size_t, io::BinaryReader&) const {}
};

template <class Integ, class... B>
auto colliding_pair(Integ integ, B... boundaries) {
  core::ParticleStore store;
  for (int k = 0; k < 2; ++k) {
    core::BallSpec b;
    b.position = Vec3(k * 2.01e-3, 0, 0);  // 10 µm apart: they meet after 10 µs
    b.radius = 1e-3;
    b.density = 2500;
    b.velocity = Vec3(k ? -0.5 : 0.5, 0.1 * k, 0);
    store.add_ball(b);
  }
  core::GroupTable<contact::Linear> table({"ball"});
  contact::LinearParams lin;
  lin.effective_modulus = 1e9;
  lin.stiffness_ratio = 1.5;
  lin.friction = 0.3;
  table.set_unbonded<contact::Linear>(0, 0, lin);
  return Simulation<ContactLaws<contact::Linear>, Integ, B...>(std::move(store), std::move(table), std::move(integ),
                                                              std::move(boundaries)...);
}
}  // namespace

TEST_CASE("traits are read by value: clears_forces = false makes the engine clear the forces") {
  auto plain = colliding_pair(integrator::VelocityVerlet{});
  auto self_clearing = colliding_pair(NonClearingVerlet{});
  for (int s = 0; s < 4000; ++s) plain.step(1e-8), self_clearing.step(1e-8);
  // The pair collided (forces acted), and the two runs are the same step for step.
  CHECK(plain.particles().vx[0] < 0.5);
  for (std::size_t i = 0; i < 2; ++i) {
    CHECK(self_clearing.particles().x[i] == plain.particles().x[i]);
    CHECK(self_clearing.particles().vx[i] == plain.particles().vx[i]);
    CHECK(self_clearing.particles().vy[i] == plain.particles().vy[i]);
  }
}

TEST_CASE("traits are read by value: only a boundary with has_contacts = true is an energy group") {
  auto listed = colliding_pair(integrator::VelocityVerlet{}, NamedQuietBoundary<true>{});
  auto unlisted = colliding_pair(integrator::VelocityVerlet{}, NamedQuietBoundary<false>{});
  listed.step(1e-8), unlisted.step(1e-8);
  const auto a = listed.energy(), b = unlisted.energy();
  CHECK(a.groups.size() == b.groups.size() + 1);
  CHECK(a.groups.back().name == "named");
}

TEST_CASE("particle columns are aligned for SIMD and do not share a page offset") {
  core::ParticleStore store;
  for (int i = 0; i < 30000; ++i) {
    core::BallSpec b;
    b.position = Vec3(i, 0, 0);
    b.radius = 0.1;
    b.density = 1000;
    store.add_ball(b);
  }
  const core::Column* columns[] = {&store.x, &store.y, &store.z, &store.vx, &store.vy, &store.vz,
                                   &store.fx, &store.fy, &store.fz, &store.inv_mass};
  std::set<std::uintptr_t> offsets;
  for (const core::Column* c : columns) {
    const auto address = reinterpret_cast<std::uintptr_t>(c->data());
    CHECK(address % 64 == 0);
    offsets.insert(address % 4096);
  }
  CHECK(offsets.size() >= 8);  // the skew spreads the columns over the L1 sets
}
