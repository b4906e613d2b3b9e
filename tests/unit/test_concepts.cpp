// Every policy satisfies its concept, and a broken one does not.
#include <doctest/doctest.h>

#include <set>

#include <sfrcdem/sfrcdem.hpp>

using namespace sfrcdem;
using Store = core::ParticleStore;

static_assert(ContactLaw<contact::Linear>);
static_assert(Integrator<integrator::VelocityVerlet, Store>);
static_assert(Integrator<integrator::CentralDifference, Store>);
static_assert(Boundary<boundary::Gravity, Store>);
static_assert(Boundary<boundary::PlaneWall<contact::Linear>, Store>);
static_assert(Boundary<boundary::CylinderWall<contact::Linear>, Store>);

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
}  // namespace

static_assert(!ContactLaw<LawWithoutForce>);
static_assert(!Integrator<IntegratorWithoutPostForce, Store>);
static_assert(!Boundary<BoundaryWithoutWork, Store>);

TEST_CASE("policy concepts are checked at compile time") { CHECK(true); }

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
