// Mass properties of pebble unions (core/mass_properties.hpp) and rigid-body helpers
// (core/rigid_body.hpp), against closed forms derived below.
#include <doctest/doctest.h>

#include "support/approx.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "sfrcdem/core/mass_properties.hpp"
#include "sfrcdem/core/rigid_body.hpp"

using namespace sfrcdem;
using namespace sfrcdem::core;

namespace {

constexpr double pi = std::numbers::pi;

double ball_volume(double r) { return 4.0 / 3.0 * pi * r * r * r; }

double relative_matrix_error(const Mat3& a, const Mat3& b) {
  return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
}

Quat random_rotation(std::mt19937_64& rng) {
  std::normal_distribution<double> gauss;
  return Quat(gauss(rng), gauss(rng), gauss(rng), gauss(rng)).normalized();
}

// Spherical cap of a ball of radius r, height h (0 ≤ h ≤ 2r), cut by a plane at distance r − h
// from the centre; z is the distance from the ball's centre along the cap's axis. Slicing the cap
// into discs of radius a(z)² = r² − z², z ∈ [r − h, r], and integrating (density 1):
//   V      = ∫ π a² dz                       = π h² (3r − h) / 3
//   ∫ z    = ∫ π a² z dz                     = V · 3 (2r − h)² / (4 (3r − h))
//   ∫ x²   = ∫ π a⁴/4 dz  (a disc's ∫x² is π a⁴/4; axial inertia I_zz = 2∫x² = π h³(3h² − 15rh + 20r²)/30)
//   ∫ z²   = ∫ π a² z² dz
// (the polynomials are integrated exactly by their antiderivatives below).
struct AxialMoments {  // moments of an axisymmetric solid about a point on its axis (density 1)
  double volume = 0, first = 0, axial_sq = 0, radial_sq = 0;  // ∫1, ∫z, ∫z², ∫x² (= ∫y²)
};

AxialMoments cap_moments(double r, double h) {
  const auto antiderivative = [r](double z) {
    AxialMoments m;
    const double r2 = r * r;
    m.volume = pi * (r2 * z - z * z * z / 3.0);
    m.first = pi * (r2 * z * z / 2.0 - z * z * z * z / 4.0);
    m.axial_sq = pi * (r2 * z * z * z / 3.0 - z * z * z * z * z / 5.0);
    // ∫ π (r² − z²)²/4 dz
    m.radial_sq = pi / 4.0 * (r2 * r2 * z - 2.0 * r2 * z * z * z / 3.0 + z * z * z * z * z / 5.0);
    return m;
  };
  const AxialMoments top = antiderivative(r), bottom = antiderivative(r - h);
  return {top.volume - bottom.volume, top.first - bottom.first, top.axial_sq - bottom.axial_sq,
          top.radial_sq - bottom.radial_sq};
}

// Moves the moments of a solid from a frame with origin o, axis +z to the frame with origin o',
// where the solid's origin sits at z = shift and its axis points along sign·z.
AxialMoments place(const AxialMoments& m, double shift, double sign) {
  return {m.volume, shift * m.volume + sign * m.first,
          shift * shift * m.volume + 2.0 * shift * sign * m.first + m.axial_sq, m.radial_sq};
}

AxialMoments combine(const AxialMoments& a, const AxialMoments& b, double sign_b) {
  return {a.volume + sign_b * b.volume, a.first + sign_b * b.first, a.axial_sq + sign_b * b.axial_sq,
          a.radial_sq + sign_b * b.radial_sq};
}

struct TwoBallExact {
  double volume, centroid, axial, transverse;  // centroid along the axis from ball 1; I for density 1
};

// Union of ball 1 (radius r1, at z = 0) and ball 2 (radius r2, at z = d), 0 < d < r1 + r2, neither
// inside the other: union = ball 1 + ball 2 − lens, and the lens is two caps on either side of the
// radical plane z = t, t = (d² + r1² − r2²)/(2d): the cap of ball 1 of height h1 = r1 − t pointing
// to +z, and the cap of ball 2 of height h2 = r2 − (d − t) pointing to −z.
TwoBallExact two_ball_union(double r1, double r2, double d) {
  const double t = (d * d + r1 * r1 - r2 * r2) / (2.0 * d);
  const double h1 = r1 - t, h2 = r2 - (d - t);
  const AxialMoments ball1 = cap_moments(r1, 2.0 * r1), ball2 = cap_moments(r2, 2.0 * r2);
  AxialMoments u = combine(place(ball1, 0.0, 1.0), place(ball2, d, 1.0), 1.0);
  u = combine(u, place(cap_moments(r1, h1), 0.0, 1.0), -1.0);
  u = combine(u, place(cap_moments(r2, h2), d, -1.0), -1.0);
  const double zc = u.first / u.volume;
  const double axial_sq_c = u.axial_sq - u.volume * zc * zc;  // ∫(z − zc)²
  return {u.volume, zc, 2.0 * u.radial_sq, u.radial_sq + axial_sq_c};
}

/// Mass properties of a two-ball union with axis `axis`, from the closed forms.
MassProperties two_ball_expected(const Vec3& c1, double r1, const Vec3& axis, double r2, double d, double rho) {
  const TwoBallExact e = two_ball_union(r1, r2, d);
  MassProperties m;
  m.volume = e.volume;
  m.mass = rho * e.volume;
  m.centroid = c1 + e.centroid * axis;
  m.inertia = rho * (e.transverse * Mat3::Identity() + (e.axial - e.transverse) * axis * axis.transpose());
  return m;
}

std::vector<Pebble> random_overlapping_clump(std::mt19937_64& rng, int count, double r_scale) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0), size(0.5, 1.0);
  std::vector<Pebble> pebbles;
  for (int i = 0; i < count; ++i) {
    // Centres in an ellipsoid-ish box so neighbours overlap.
    pebbles.push_back({r_scale * Vec3(2.0 * unit(rng), 1.2 * unit(rng), 0.7 * unit(rng)), r_scale * size(rng)});
  }
  return pebbles;
}

}  // namespace

TEST_CASE("the closed forms for two equal balls reduce to the known limits") {
  // Sympy simplification of the cap formulas for r1 = r2 = r (docs/clumps.md):
  //   V = π (4r − d)(2r + d)²/12, I_axial = π (2r + d)³ (3d² − 18dr + 32r²)/480,
  //   I_transverse = π (2r + d)³ (d² − 6dr + 64r²)/960   (density 1)
  for (double d : {0.1, 0.5, 1.0, 1.5, 1.9}) {
    const double r = 1.0;
    const TwoBallExact e = two_ball_union(r, r, d);
    CHECK(e.volume == sfrcdem::testing::approx(pi * (4 * r - d) * (2 * r + d) * (2 * r + d) / 12).epsilon(1e-13));
    CHECK(e.axial == sfrcdem::testing::approx(pi * std::pow(2 * r + d, 3) * (3 * d * d - 18 * d * r + 32 * r * r) / 480)
                         .epsilon(1e-13));
    CHECK(e.transverse == sfrcdem::testing::approx(pi * std::pow(2 * r + d, 3) * (d * d - 6 * d * r + 64 * r * r) / 960)
                              .epsilon(1e-13));
    CHECK(e.centroid == sfrcdem::testing::approx(0.5 * d).epsilon(1e-13));
  }
  // d → 2r: two touching balls (I_axial = 4/5 m r², I_transverse = 2.8 m r², m of one ball).
  const TwoBallExact touching = two_ball_union(1.0, 1.0, 2.0 - 1e-9);
  CHECK(touching.axial == sfrcdem::testing::approx(0.8 * ball_volume(1.0)).epsilon(1e-8));
  CHECK(touching.transverse == sfrcdem::testing::approx(2.8 * ball_volume(1.0)).epsilon(1e-8));
}

TEST_CASE("a single ball is exact with both methods") {
  const double r = 1.3e-3, rho = 2650.0;
  const Pebble ball[] = {{Vec3(0.4, -2.0, 7.5), r}};
  const double m = rho * ball_volume(r);
  for (MassIntegration method : {MassIntegration::exact_sum, MassIntegration::union_grid}) {
    const MassProperties p = mass_properties(ball, rho, {method});
    CHECK(p.volume == sfrcdem::testing::approx(ball_volume(r)).epsilon(1e-13));
    CHECK(p.mass == sfrcdem::testing::approx(m).epsilon(1e-13));
    CHECK((p.centroid - ball[0].position).norm() < 1e-12 * r + 1e-15);
    CHECK(relative_matrix_error(p.inertia, 0.4 * m * r * r * Mat3::Identity()) < 1e-12);
  }
  const ClumpTemplate t = make_clump_template(ball, rho);
  CHECK(t.method == MassIntegration::exact_sum);
  CHECK(t.principal.orientation.isApprox(Quat::Identity()));  // isotropic: the identity frame
  CHECK(t.offsets.front().norm() < 1e-15);
}

TEST_CASE("two touching equal balls: I_axial = 4/5 m r^2, I_transverse = 2.8 m r^2") {
  std::mt19937_64 rng(11);
  const double r = 0.7e-3, rho = 7800.0, m = rho * ball_volume(r);
  for (int trial = 0; trial < 5; ++trial) {
    const Vec3 axis = random_rotation(rng) * Vec3::UnitX();
    const Vec3 c = Vec3(0.01, 0.02, -0.03) * trial;
    const Pebble pair[] = {{c - r * axis, r}, {c + r * axis, r}};
    CHECK_FALSE(pebbles_overlap(pair));
    for (MassIntegration method : {MassIntegration::automatic, MassIntegration::union_grid}) {
      const ClumpTemplate t = make_clump_template(pair, rho, {method});
      CHECK(t.properties.mass == sfrcdem::testing::approx(2 * m).epsilon(1e-10));
      CHECK((t.properties.centroid - c).norm() < 1e-10 * r);
      CHECK(t.principal.moments[0] == sfrcdem::testing::approx(0.8 * m * r * r).epsilon(1e-10));
      CHECK(t.principal.moments[1] == sfrcdem::testing::approx(2.8 * m * r * r).epsilon(1e-10));
      CHECK(t.principal.moments[2] == sfrcdem::testing::approx(2.8 * m * r * r).epsilon(1e-10));
      // The first principal axis is the line of centres.
      CHECK(std::abs((t.principal.orientation * Vec3::UnitX()).dot(axis)) == sfrcdem::testing::approx(1.0).epsilon(1e-10));
    }
  }
}

TEST_CASE("union of two overlapping balls matches the lens/cap formulas") {
  std::mt19937_64 rng(5);
  const double rho = 2400.0;
  double worst = 0.0;
  struct Case {
    double r1, r2, d;
  };
  const Case cases[] = {{1.0, 1.0, 0.2}, {1.0, 1.0, 0.6}, {1.0, 1.0, 1.0}, {1.0, 1.0, 1.4}, {1.0, 1.0, 1.8},
                        {1.0, 1.0, 1.99}, {1.0, 0.6, 0.7}, {1.0, 0.5, 1.2}, {0.8, 1.1, 1.5}, {1.0, 0.3, 0.9}};
  for (const Case& k : cases) {
    const double scale = 1e-3;  // millimetre pebbles, SI units
    const Vec3 axis = random_rotation(rng) * Vec3::UnitZ();
    const Vec3 c1(0.05, -0.02, 0.3);
    const Pebble pair[] = {{c1, k.r1 * scale}, {c1 + k.d * scale * axis, k.r2 * scale}};
    const MassProperties expected = two_ball_expected(c1, k.r1 * scale, axis, k.r2 * scale, k.d * scale, rho);
    const MassProperties p = mass_properties(pair, rho);
    const double dv = std::abs(p.volume / expected.volume - 1.0);
    const double di = relative_matrix_error(p.inertia, expected.inertia);
    const double dc = (p.centroid - expected.centroid).norm() / scale;
    worst = std::max({worst, dv, di, dc});
    CHECK(dv < 1e-4);
    CHECK(di < 1e-4);
    CHECK(dc < 1e-4);
    // The 1 % of the brief holds with a very coarse quadrature too.
    const MassProperties coarse = sphere_union_mass_properties(pair, rho, 0.5);
    CHECK(relative_matrix_error(coarse.inertia, expected.inertia) < 1e-2);
  }
  MESSAGE("two-ball union, default resolution: worst relative error " << worst);
}

TEST_CASE("non-overlapping random sets: union quadrature equals the exact sum") {
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), size(0.3e-3, 1.0e-3);
  for (int trial = 0; trial < 10; ++trial) {
    std::vector<Pebble> pebbles;
    while (pebbles.size() < 12) {
      const Pebble candidate{Vec3(unit(rng), unit(rng), unit(rng)) * 4e-3, size(rng)};
      bool clear = true;
      for (const Pebble& p : pebbles) {
        clear = clear && (p.position - candidate.position).norm() > p.radius + candidate.radius;
      }
      if (clear) pebbles.push_back(candidate);
    }
    CHECK_FALSE(pebbles_overlap(pebbles));
    const MassProperties exact = sphere_sum_mass_properties(pebbles, 2500.0);
    const MassProperties grid = sphere_union_mass_properties(pebbles, 2500.0);
    // Disjoint balls: each plane cuts disjoint disks, the integrand is a polynomial between the
    // poles, and 4-point Gauss integrates it exactly — only round-off remains.
    CHECK(grid.volume == sfrcdem::testing::approx(exact.volume).epsilon(1e-11));
    CHECK((grid.centroid - exact.centroid).norm() < 1e-11 * 4e-3);
    CHECK(relative_matrix_error(grid.inertia, exact.inertia) < 1e-11);
    CHECK(make_clump_template(pebbles, 2500.0).method == MassIntegration::exact_sum);
  }
}

TEST_CASE("overlapping pebbles: the exact sum overcounts, the union does not") {
  const Pebble pair[] = {{Vec3::Zero(), 1.0}, {Vec3(1.0, 0.0, 0.0), 1.0}};
  CHECK(pebbles_overlap(pair));
  const MassProperties sum = sphere_sum_mass_properties(pair, 1.0);
  const MassProperties u = mass_properties(pair, 1.0);
  CHECK(sum.volume == sfrcdem::testing::approx(2 * ball_volume(1.0)));
  CHECK(u.volume == sfrcdem::testing::approx(two_ball_union(1.0, 1.0, 1.0).volume).epsilon(1e-5));
  CHECK(make_clump_template(pair, 1.0).method == MassIntegration::union_grid);
  // A ball inside another, and a duplicate, add nothing.
  const Pebble nested[] = {{Vec3::Zero(), 1.0}, {Vec3(0.2, 0.1, 0.0), 0.5}, {Vec3::Zero(), 1.0}};
  const MassProperties n = sphere_union_mass_properties(nested, 1.0);
  CHECK(n.volume == sfrcdem::testing::approx(ball_volume(1.0)).epsilon(1e-13));
  CHECK(relative_matrix_error(n.inertia, 0.4 * ball_volume(1.0) * Mat3::Identity()) < 1e-12);
}

TEST_CASE("union mass properties converge with slabs_per_radius and are invariant under rigid motion") {
  std::mt19937_64 rng(8);
  double worst_rotation = 0.0;
  for (int trial = 0; trial < 6; ++trial) {
    const std::vector<Pebble> pebbles = random_overlapping_clump(rng, 10 + 3 * trial, 1e-3);
    REQUIRE(pebbles_overlap(pebbles));
    const double rho = 2700.0;
    const MassProperties p = mass_properties(pebbles, rho);
    const MassProperties fine = sphere_union_mass_properties(pebbles, rho, 32.0);
    CHECK(relative_matrix_error(p.inertia, fine.inertia) < 5e-5);
    CHECK(p.volume == sfrcdem::testing::approx(fine.volume).epsilon(5e-5));

    // Translation: the quadrature works about the bounding-box centre, so only round-off changes.
    const Vec3 shift(12.5, -3.25, 0.75);
    std::vector<Pebble> moved = pebbles;
    for (Pebble& q : moved) q.position += shift;
    const MassProperties t = mass_properties(moved, rho);
    CHECK(t.volume == sfrcdem::testing::approx(p.volume).epsilon(1e-9));
    CHECK((t.centroid - shift - p.centroid).norm() < 1e-9 * 1e-3);
    CHECK(relative_matrix_error(t.inertia, p.inertia) < 1e-8);

    // Rotation + translation: centroid and tensor transform, to the quadrature tolerance.
    const Quat rotation = random_rotation(rng);
    std::vector<Pebble> turned = pebbles;
    for (Pebble& q : turned) q.position = rotation * q.position + shift;
    const MassProperties r = mass_properties(turned, rho);
    const Mat3 rm = rotation.toRotationMatrix();
    const double dr = relative_matrix_error(r.inertia, rm * p.inertia * rm.transpose());
    worst_rotation = std::max(worst_rotation, dr);
    CHECK(r.volume == sfrcdem::testing::approx(p.volume).epsilon(5e-5));
    CHECK((r.centroid - (rotation * p.centroid + shift)).norm() < 5e-5 * 1e-3);
    CHECK(dr < 5e-5);
    const PrincipalAxes a = principal_axes(p.inertia), b = principal_axes(r.inertia);
    CHECK((a.moments - b.moments).norm() < 5e-5 * a.moments.norm());
  }
  MESSAGE("rotation invariance of the union inertia: worst relative difference " << worst_rotation);
}

TEST_CASE("principal frame is right-handed and reproduces the tensor and the pebble positions") {
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 10; ++trial) {
    const std::vector<Pebble> pebbles = random_overlapping_clump(rng, 8, 2e-3);
    const ClumpTemplate t = make_clump_template(pebbles, 2500.0);
    const Mat3 r = t.principal.orientation.toRotationMatrix();
    CHECK(r.determinant() == sfrcdem::testing::approx(1.0).epsilon(1e-12));
    CHECK((r.transpose() * r - Mat3::Identity()).norm() < 1e-12);
    CHECK(t.principal.moments[0] <= t.principal.moments[1]);
    CHECK(t.principal.moments[1] <= t.principal.moments[2]);
    CHECK(relative_matrix_error(r * t.principal.moments.asDiagonal() * r.transpose(), t.properties.inertia) < 1e-12);
    const RigidBody body = t.body_at_rest();
    CHECK_NOTHROW(body.validate());
    for (std::size_t p = 0; p < pebbles.size(); ++p) {
      CHECK((body.pebble_position(t.offsets[p]) - pebbles[p].position).norm() < 1e-12 * 2e-3);
      CHECK(t.radii[p] == pebbles[p].radius);
    }
    // The same pebbles placed at their body-frame offsets have a diagonal inertia tensor.
    std::vector<Pebble> in_body;
    for (std::size_t p = 0; p < pebbles.size(); ++p) in_body.push_back({t.offsets[p], t.radii[p]});
    const MassProperties b = mass_properties(in_body, 2500.0);
    CHECK(b.centroid.norm() < 1e-5 * 2e-3);
    Mat3 off = b.inertia;
    off.diagonal().setZero();
    CHECK(off.cwiseAbs().maxCoeff() < 1e-4 * t.principal.moments[2]);
    CHECK((b.inertia.diagonal() - t.principal.moments).norm() < 1e-4 * t.principal.moments.norm());
  }
}

TEST_CASE("rigid body helpers: inertia, angular velocity, energy, pebble kinematics, load sums") {
  std::mt19937_64 rng(17);
  std::normal_distribution<double> gauss;
  const auto random_vec = [&] { return Vec3(gauss(rng), gauss(rng), gauss(rng)); };
  for (int trial = 0; trial < 50; ++trial) {
    RigidBody b;
    b.mass = 3.0;
    b.principal_inertia = Vec3(1.0, 1.7, 2.2);
    b.orientation = random_rotation(rng);
    b.position = random_vec();
    b.velocity = random_vec();
    const Vec3 omega = random_vec();
    b.set_angular_velocity(omega);
    const Mat3 inertia = b.inertia_space();
    CHECK((inertia * omega - b.angular_momentum).norm() < 1e-12 * b.angular_momentum.norm());
    CHECK((b.inverse_inertia_space() * inertia - Mat3::Identity()).norm() < 1e-12);
    CHECK((b.angular_velocity_from_momentum() - omega).norm() < 1e-12 * omega.norm());
    CHECK(b.rotational_kinetic_energy() == sfrcdem::testing::approx(0.5 * omega.dot(inertia * omega)).epsilon(1e-12));
    CHECK(b.kinetic_energy() ==
          sfrcdem::testing::approx(0.5 * b.mass * b.velocity.squaredNorm() + 0.5 * omega.dot(inertia * omega)).epsilon(1e-12));

    // Pebbles: positions, velocities, and the virtual-power identity Σ(F_p·v_p + M_p·ω) = F·v + M·ω,
    // which holds only if F and M are the right resultants.
    std::vector<Vec3> offsets, positions(4), velocities(4), forces, moments;
    for (int p = 0; p < 4; ++p) {
      offsets.push_back(random_vec());
      forces.push_back(random_vec());
      moments.push_back(random_vec());
    }
    pebble_positions(b, offsets, positions);
    pebble_velocities(b, positions, velocities);
    double pebble_power = 0.0;
    for (int p = 0; p < 4; ++p) {
      CHECK((positions[p] - b.position - b.rotation() * offsets[p]).norm() < 1e-12);
      pebble_power += forces[p].dot(velocities[p]) + moments[p].dot(omega);
    }
    const BodyLoad load = sum_pebble_loads(b.position, positions, forces, moments);
    CHECK(pebble_power == sfrcdem::testing::approx(load.force.dot(b.velocity) + load.moment.dot(omega)).epsilon(1e-12));
    BodyLoad manual;
    for (int p = 0; p < 4; ++p) manual.add(b.position, positions[p], forces[p], moments[p]);
    CHECK(manual.force == load.force);
    CHECK(manual.moment == load.moment);
  }
  // A couple: zero force, moment independent of the reference point.
  const Vec3 f(0.0, 1.0, 0.0);
  const Vec3 xs[] = {Vec3(1.0, 0.0, 0.0), Vec3(-1.0, 0.0, 0.0)};
  const Vec3 fs[] = {f, -f};
  const BodyLoad couple = sum_pebble_loads(Vec3(5.0, 2.0, 1.0), xs, fs);
  CHECK(couple.force.norm() == 0.0);
  CHECK((couple.moment - Vec3(0.0, 0.0, 2.0)).norm() < 1e-15);
}

TEST_CASE("bad input throws InputError naming the field") {
  const auto message = [](auto&& call) -> std::string {
    try {
      call();
    } catch (const InputError& e) {
      return e.what();
    }
    return "no InputError";
  };
  const auto contains = [](const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
  };
  const Pebble good[] = {{Vec3::Zero(), 1e-3}, {Vec3(1e-3, 0.0, 0.0), 1e-3}};
  const Pebble negative[] = {{Vec3::Zero(), 1e-3}, {Vec3(1e-3, 0.0, 0.0), -1e-3}};
  const Pebble nan_position[] = {{Vec3(std::nan(""), 0.0, 0.0), 1e-3}};
  const Pebble zero_radius[] = {{Vec3::Zero(), 0.0}};
  CHECK(contains(message([&] { mass_properties(negative, 2500.0); }), "pebbles[1].radius must be > 0"));
  CHECK(contains(message([&] { mass_properties(zero_radius, 2500.0); }), "pebbles[0].radius"));
  CHECK(contains(message([&] { mass_properties(nan_position, 2500.0); }), "pebbles[0].position.x must be finite"));
  CHECK(contains(message([&] { mass_properties(good, -1.0); }), "density must be > 0"));
  CHECK(contains(message([&] { mass_properties(good, std::nan("")); }), "density"));
  CHECK(contains(message([&] { mass_properties(std::span<const Pebble>{}, 2500.0); }), "pebbles"));
  CHECK(contains(message([&] { sphere_union_mass_properties(good, 2500.0, 0.0); }), "slabs_per_radius"));
  CHECK(contains(message([&] { make_clump_template(negative, 2500.0); }), "pebbles[1].radius"));
  Mat3 nan_inertia = Mat3::Identity();
  nan_inertia(1, 2) = std::nan("");
  CHECK(contains(message([&] { principal_axes(nan_inertia); }), "inertia(1,2)"));
  CHECK(contains(message([&] { principal_axes(-Mat3::Identity()); }), "inertia"));

  RigidBody body;
  body.mass = 1.0;
  body.principal_inertia = Vec3(1.0, 1.0, 1.0);
  CHECK_NOTHROW(body.validate());
  RigidBody b = body;
  b.mass = -2.0;
  CHECK(contains(message([&] { b.validate("clump 4: "); }), "clump 4: mass must be > 0"));
  b = body;
  b.principal_inertia = Vec3(1.0, 0.0, 1.0);
  CHECK(contains(message([&] { b.validate(); }), "principal_inertia[1] must be > 0"));
  b = body;
  b.principal_inertia = Vec3(1.0, 1.0, 3.0);  // I3 > I1 + I2: no mass distribution has this
  CHECK(contains(message([&] { b.validate(); }), "principal_inertia[2]"));
  b = body;
  b.principal_inertia.x() = std::nan("");
  CHECK(contains(message([&] { b.validate(); }), "principal_inertia[0]"));
  b = body;
  b.velocity.y() = std::nan("");
  CHECK(contains(message([&] { b.validate(); }), "velocity.y must be finite"));
  b = body;
  b.angular_momentum.z() = std::numeric_limits<double>::infinity();
  CHECK(contains(message([&] { b.validate(); }), "angular_momentum.z"));
  b = body;
  b.orientation = Quat(0.5, 0.0, 0.0, 0.0);
  CHECK(contains(message([&] { b.validate(); }), "orientation must be a unit quaternion"));
  b = body;
  b.position.x() = std::nan("");
  CHECK(contains(message([&] { b.validate(); }), "position.x"));
}
