#include <doctest/doctest.h>

#include "support/approx.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

#include "sfrcdem/specimen/gradation.hpp"

using namespace sfrcdem;
using namespace sfrcdem::specimen;

namespace {

/// A coarse-aggregate curve in metres, with an empty bin (12.5–13.2 mm) and fines below 4.75 mm.
Gradation coarse() {
  return Gradation({{4.75e-3, 5.0}, {9.5e-3, 35.0}, {12.5e-3, 60.0}, {13.2e-3, 60.0}, {16e-3, 90.0}, {19e-3, 100.0}});
}

std::string error_of(auto&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "no exception";
}

/// Kolmogorov–Smirnov statistic of the sample against the CDF F.
double ks_statistic(std::vector<double> x, const std::function<double(double)>& cdf) {
  std::sort(x.begin(), x.end());
  const double m = static_cast<double>(x.size());
  double d = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double f = cdf(x[i]);
    d = std::max({d, std::abs(f - i / m), std::abs(f - (i + 1) / m)});
  }
  return d;
}

}  // namespace

TEST_CASE("gradation: interpolation, renormalisation and the two CDFs") {
  const Gradation g = coarse();
  CHECK(g.min_size() == 4.75e-3);
  CHECK(g.max_size() == 19e-3);
  CHECK(g.percent_passing(7.125e-3) == sfrcdem::testing::approx(20.0));
  CHECK(g.percent_passing(1e-3) == 5.0);
  CHECK(g.percent_passing(30e-3) == 100.0);
  CHECK(g.mass_fraction_below(4.75e-3) == 0.0);
  CHECK(g.mass_fraction_below(9.5e-3) == sfrcdem::testing::approx(30.0 / 95.0));
  CHECK(g.mass_fraction_below(13.0e-3) == sfrcdem::testing::approx(55.0 / 95.0));  // the empty bin
  CHECK(g.mass_fraction_below(19e-3) == 1.0);
  for (double u : {0.0, 0.1, 0.3, 0.5, 0.577, 0.9, 0.999}) {
    CHECK(g.mass_fraction_below(g.size_at_mass_fraction(u)) == sfrcdem::testing::approx(u).epsilon(1e-12));
    CHECK(g.number_fraction_below(g.size_at_number_fraction(u)) == sfrcdem::testing::approx(u).epsilon(1e-12));
  }
  // The number density is f(d)/d³ up to one constant: compare finite-difference slopes.
  double ratio0 = 0.0;
  for (double d : {5e-3, 8e-3, 10e-3, 12e-3, 14e-3, 18e-3}) {
    const double h = 1e-7;
    const double dn = (g.number_fraction_below(d + h) - g.number_fraction_below(d - h)) / (2 * h);
    const double dm = (g.mass_fraction_below(d + h) - g.mass_fraction_below(d - h)) / (2 * h);
    const double ratio = dn / (dm / (d * d * d));
    if (ratio0 == 0.0) ratio0 = ratio;
    CHECK(ratio == sfrcdem::testing::approx(ratio0).epsilon(1e-5));
  }
}

TEST_CASE("gradation: sampling reproduces the sieve curve (Kolmogorov-Smirnov)") {
  const Gradation g = coarse();
  Rng rng(2025);
  const int m = 20000;
  // At significance 0.001 the KS critical value is 1.95/√m.
  const double critical = 1.95 / std::sqrt(static_cast<double>(m));
  std::vector<double> by_mass(m), by_number(m);
  for (int i = 0; i < m; ++i) by_mass[i] = g.sample_by_mass(rng);
  for (int i = 0; i < m; ++i) by_number[i] = g.sample_by_number(rng);
  const double d_mass = ks_statistic(by_mass, [&](double d) { return g.mass_fraction_below(d); });
  const double d_number = ks_statistic(by_number, [&](double d) { return g.number_fraction_below(d); });
  MESSAGE("KS D: by mass " << d_mass << ", by number " << d_number << " (critical " << critical << ")");
  CHECK(d_mass < critical);
  CHECK(d_number < critical);
  for (double d : by_mass) CHECK((d >= g.min_size() && d <= g.max_size()));
  // Sizes drawn by number, weighted by volume (d³), follow the sieve curve by mass. Weighted KS with
  // the effective sample size (Σw)²/Σw².
  std::sort(by_number.begin(), by_number.end());
  double total = 0.0, total2 = 0.0;
  for (double d : by_number) {
    total += d * d * d;
    total2 += std::pow(d, 6);
  }
  const double n_eff = total * total / total2;
  double cumulative = 0.0, dw = 0.0;
  for (double d : by_number) {
    const double f = g.mass_fraction_below(d);
    dw = std::max(dw, std::abs(f - cumulative / total));
    cumulative += d * d * d;
    dw = std::max(dw, std::abs(f - cumulative / total));
  }
  MESSAGE("volume-weighted KS D of number samples: " << dw << " (n_eff " << n_eff << ")");
  CHECK(dw < 1.95 / std::sqrt(n_eff));
  // E[d³] by number: the closed form against the sample mean.
  CHECK(total / m == sfrcdem::testing::approx(g.mean_cubed_size_by_number()).epsilon(0.02));
}

TEST_CASE("gradation: sample_for_volume meets the target bin by bin") {
  const Gradation g = coarse();
  const double c = 0.52;       // unit volume of a template (volume at sieve size 1)
  const double target = 2e-4;  // m³: about 40 % of a Ø75 × 150 mm cylinder's 6.6e-4 m³
  Rng rng(8);
  const std::vector<double> sizes = g.sample_for_volume(target, c, rng);
  CHECK(std::is_sorted(sizes.begin(), sizes.end(), std::greater<>()));
  double total = 0.0;
  for (double d : sizes) total += c * d * d * d;
  const double largest = c * std::pow(g.max_size(), 3);
  MESSAGE(sizes.size() << " particles, volume " << total << " m³ for target " << target);
  CHECK(std::abs(total - target) <= largest);
  // Mass fraction per bin within about one particle of its quota (carry-over included).
  const auto& p = g.points();
  for (std::size_t k = 0; k + 1 < p.size(); ++k) {
    double in_bin = 0.0;
    for (double d : sizes)
      if (d >= p[k].size && d < p[k + 1].size) in_bin += c * d * d * d;
    const double expected = (g.mass_fraction_below(p[k + 1].size) - g.mass_fraction_below(p[k].size)) * target;
    // The bin's own last particle plus the carry from the coarser bins (at most one of theirs).
    CHECK(std::abs(in_bin - expected) <= c * std::pow(p[k + 1].size, 3) + largest);
  }
  Rng again(8);
  CHECK(g.sample_for_volume(target, c, again) == sizes);
}

TEST_CASE("gradation: bad curves throw InputError naming the field and index") {
  CHECK(error_of([] { Gradation g({{1e-3, 50.0}}); }).find("points must hold at least 2") != std::string::npos);
  CHECK(error_of([] { Gradation g({{5e-3, 0.0}, {10e-3, 50.0}, {10e-3, 100.0}}); }).find("points[2].size") !=
        std::string::npos);
  CHECK(error_of([] { Gradation g({{5e-3, 0.0}, {10e-3, 50.0}, {8e-3, 100.0}}); }).find("strictly increasing") !=
        std::string::npos);
  CHECK(error_of([] { Gradation g({{5e-3, 10.0}, {10e-3, 5.0}, {20e-3, 100.0}}); })
            .find("points[1].percent_passing") != std::string::npos);
  CHECK(error_of([] { Gradation g({{5e-3, 0.0}, {10e-3, 101.0}}); }).find("in [0, 100]") != std::string::npos);
  CHECK(error_of([] { Gradation g({{-5e-3, 0.0}, {10e-3, 100.0}}); }).find("points[0].size must be > 0") !=
        std::string::npos);
  CHECK(error_of([] { Gradation g({{5e-3, 40.0}, {10e-3, 40.0}}); }).find("hold some mass") != std::string::npos);
  CHECK(error_of([] { Gradation g({{5e-3, 0.0}, {NAN, 100.0}}, "aggregate.gradation."); })
            .find("aggregate.gradation.points[1].size") != std::string::npos);
}

TEST_CASE("uniform radius: defaults, sampling, mean volume, validation") {
  const UniformRadius r;
  CHECK(r.min_radius == 0.45e-3);
  CHECK(r.max_radius == 0.72e-3);
  r.validate();
  Rng rng(4);
  double sum = 0.0, sum_v = 0.0;
  const int m = 100000;
  for (int i = 0; i < m; ++i) {
    const double x = r.sample(rng);
    CHECK((x >= r.min_radius && x < r.max_radius));
    sum += x;
    sum_v += 4.0 / 3.0 * std::numbers::pi * x * x * x;
  }
  CHECK(sum / m == sfrcdem::testing::approx(r.mean_radius()).epsilon(2e-3));
  CHECK(sum_v / m == sfrcdem::testing::approx(r.mean_volume()).epsilon(5e-3));
  UniformRadius bad{0.8e-3, 0.5e-3};
  CHECK(error_of([&] { bad.validate("matrix."); }).find("matrix.max_radius must be >= min_radius") !=
        std::string::npos);
  UniformRadius zero{0.0, 0.5e-3};
  CHECK(error_of([&] { zero.validate(); }).find("min_radius must be > 0") != std::string::npos);
  const UniformRadius mono{0.5e-3, 0.5e-3};
  CHECK(mono.mean_volume() == sfrcdem::testing::approx(4.0 / 3.0 * std::numbers::pi * 1.25e-10));
}
