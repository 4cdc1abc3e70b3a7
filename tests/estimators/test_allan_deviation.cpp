// Allan deviation against published reference values (NBS14 data sets, NIST SP 1065 / Stable32)
// and exactly known synthetic cases; χ² statistics against tabulated quantiles; bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <vector>

#include "estimators/allan_deviation.hpp"
#include "estimators/allan_statistics.hpp"
#include "rig/sim/normal.hpp"

namespace imurig::est {
namespace {

// The NBS14 1000-point set: n0 = 1234567890, n_{i+1} = 16807 n_i mod 2^31 − 1, values
// n_i / (2^31 − 1) for i = 0 … 999 — the seed itself is the first value.
std::vector<double> nbs14_1000() {
  std::vector<double> y;
  std::uint64_t n = 1234567890;
  for (int i = 0; i < 1000; ++i) {
    y.push_back(static_cast<double>(n) / 2147483647.0);
    n = (16807 * n) % 2147483647;
  }
  return y;
}

const std::vector<double> kNbs14Nine = {892, 809, 823, 798, 671, 644, 883, 903, 677};

AllanOptions at(std::vector<std::int64_t> m) {
  AllanOptions o;
  o.m_values = std::move(m);
  return o;
}

void expect_relative(double actual, double expected, double tol) {
  EXPECT_LE(std::abs(actual / expected - 1.0), tol) << actual << " vs " << expected;
}

TEST(AllanNbs14, GeneratorStartsWithTheSeed) {
  const std::vector<double> y = nbs14_1000();
  EXPECT_DOUBLE_EQ(y[0], 1234567890.0 / 2147483647.0);
  EXPECT_DOUBLE_EQ(y[1], 395529916.0 / 2147483647.0);
  EXPECT_DOUBLE_EQ(y[2], 1209410747.0 / 2147483647.0);
  EXPECT_DOUBLE_EQ(y[3], 633705974.0 / 2147483647.0);
}

TEST(AllanNbs14, ThousandPointNonOverlapping) {
  const AllanCurve c = nonoverlapping_allan(nbs14_1000(), 1.0, at({1, 10, 100}));
  ASSERT_EQ(c.points.size(), 3u);
  expect_relative(c.points[0].adev, 2.922319e-01, 1e-6);
  expect_relative(c.points[1].adev, 9.965736e-02, 1e-6);
  expect_relative(c.points[2].adev, 3.897804e-02, 1e-6);
  EXPECT_EQ(c.points[0].terms, 999);
  EXPECT_EQ(c.points[1].terms, 99);
  EXPECT_EQ(c.points[2].terms, 9);
  EXPECT_DOUBLE_EQ(c.points[2].tau_s, 100.0);
}

TEST(AllanNbs14, ThousandPointOverlapping) {
  const AllanCurve c = overlapping_allan(nbs14_1000(), 1.0, at({1, 10, 100}));
  ASSERT_EQ(c.points.size(), 3u);
  expect_relative(c.points[0].adev, 2.922319e-01, 1e-6);
  expect_relative(c.points[1].adev, 9.159953e-02, 1e-6);
  expect_relative(c.points[2].adev, 3.241343e-02, 1e-6);
  EXPECT_EQ(c.points[0].terms, 999);
  EXPECT_EQ(c.points[1].terms, 981);
  EXPECT_EQ(c.points[2].terms, 801);
}

TEST(AllanNbs14, StartingAtN1FailsTheReference) {
  // A known trap with this data set: dropping the seed gives 2.923406e-01 at τ = 1.
  std::vector<double> y = nbs14_1000();
  std::uint64_t n = 1234567890;
  for (double& v : y) {
    n = (16807 * n) % 2147483647;
    v = static_cast<double>(n) / 2147483647.0;
  }
  const AllanCurve c = overlapping_allan(y, 1.0, at({1}));
  expect_relative(c.points[0].adev, 2.923406e-01, 1e-6);
}

TEST(AllanNbs14, NineValueSet) {
  const AllanCurve adev = nonoverlapping_allan(kNbs14Nine, 1.0, at({1, 2}));
  expect_relative(adev.points[0].adev, 91.22945, 1e-6);
  expect_relative(adev.points[1].adev, 115.8082, 1e-6);
  const AllanCurve oadev = overlapping_allan(kNbs14Nine, 1.0, at({1, 2}));
  expect_relative(oadev.points[0].adev, 91.22945, 1e-6);
  expect_relative(oadev.points[1].adev, 85.95287, 1e-6);
}

TEST(AllanNbs14, SamplePeriodScalesTauOnly) {
  // σ depends on the averages only; τ0 just labels the axis.
  const AllanCurve a = overlapping_allan(nbs14_1000(), 1.0, at({10}));
  const AllanCurve b = overlapping_allan(nbs14_1000(), 0.01, at({10}));
  EXPECT_DOUBLE_EQ(a.points[0].adev, b.points[0].adev);
  EXPECT_DOUBLE_EQ(b.points[0].tau_s, 0.1);
}

TEST(AllanGrid, LogOctaveAndLimit) {
  AllanOptions o;
  o.points_per_decade = 10;
  const std::vector<std::int64_t> log = allan_averaging_factors(2'520'000, o);
  EXPECT_EQ(log.front(), 1);
  EXPECT_LE(log.back(), 630'000);  // m ≤ N/4
  EXPECT_GT(log.back(), 500'000);
  for (std::size_t i = 1; i < log.size(); ++i) EXPECT_GT(log[i], log[i - 1]);
  EXPECT_EQ(log.size(), 55u);  // 1, 2, …, 10, 13, 16, 20, … below 630 000 (dupes dropped)
  o.octave = true;
  const std::vector<std::int64_t> oct = allan_averaging_factors(1000, o);
  EXPECT_EQ(oct, (std::vector<std::int64_t>{1, 2, 4, 8, 16, 32, 64, 128}));
  o.octave = false;
  o.points_per_decade = 1;
  EXPECT_EQ(allan_averaging_factors(1000, o), (std::vector<std::int64_t>{1, 10, 100}));
}

TEST(AllanSynthetic, RampIsExactAtEveryM) {
  // y = R t gives OADEV = R τ / √2 at every m (the mean and the offset cancel).
  const double r = 3e-4;
  const double tau0 = 0.01;
  std::vector<double> y(20000);
  for (std::size_t i = 0; i < y.size(); ++i) y[i] = 2.0 + r * static_cast<double>(i) * tau0;
  const AllanCurve c = overlapping_allan(y, tau0);
  ASSERT_GT(c.points.size(), 30u);
  for (const AllanPoint& p : c.points) {
    expect_relative(p.adev, r * p.tau_s / std::sqrt(2.0), 1e-8);
  }
  const AllanCurve n = nonoverlapping_allan(y, tau0);
  for (const AllanPoint& p : n.points) expect_relative(p.adev, r * p.tau_s / std::sqrt(2.0), 1e-8);
}

TEST(AllanSynthetic, WhiteNoiseMatchesSigmaSquaredTau0OverTau) {
  const double sigma = 0.07;
  const double tau0 = 0.01;
  sim::NormalGenerator g(42);
  std::vector<double> y(1'000'000);
  for (double& v : y) v = sigma * g.standard_normal();
  const AllanCurve c = overlapping_allan(y, tau0);
  for (const AllanPoint& p : c.points) {
    const double expected = sigma * sigma * tau0 / p.tau_s;
    // Within 4 standard deviations of the estimate, σ(σ̂²)/σ² = √(2/ν).
    EXPECT_NEAR(p.avar / expected, 1.0, 4.0 * std::sqrt(2.0 / p.edf)) << "m = " << p.m;
    // The reported interval brackets the estimate.
    EXPECT_LT(p.adev_lower, p.adev);
    EXPECT_GT(p.adev_upper, p.adev);
  }
  EXPECT_NEAR(c.points.front().avar / (sigma * sigma), 1.0, 0.005);
}

TEST(AllanSynthetic, RandomWalkBiasMatchesExpectation) {
  // b[k] = b[k−1] + s w[k]: E[AVAR(m)] = s²(2m² + 1)/(6m) (τ0 = 1).
  const double s = 1e-3;
  sim::NormalGenerator g(7);
  std::vector<double> y(400'000);
  double b = 0.0;
  for (double& v : y) {
    b += s * g.standard_normal();
    v = b;
  }
  const AllanCurve c = overlapping_allan(y, 1.0);
  int checked = 0;
  for (const AllanPoint& p : c.points) {
    const auto m = static_cast<double>(p.m);
    const double expected = s * s * (2.0 * m * m + 1.0) / (6.0 * m);
    const double nu = overlapping_allan_edf(PowerLawNoise::kRandomWalkFm, c.samples + 1, p.m);
    EXPECT_NEAR(p.avar / expected, 1.0, 4.0 * std::sqrt(2.0 / nu)) << "m = " << p.m;
    ++checked;
  }
  EXPECT_GT(checked, 40);
  EXPECT_NEAR(c.points.front().avar / (s * s * 0.5), 1.0, 0.01);  // m = 1: s²/2
}

TEST(AllanSynthetic, WhiteIntervalsCoverTheTruth) {
  // Over 200 seeds the 95 % intervals at m = 1, 10 and 100 contain the true σ about 95 % of the
  // time (binomial: 570 ± 7 of 600).
  int covered = 0;
  int total = 0;
  for (std::uint64_t seed = 1; seed <= 200; ++seed) {
    sim::NormalGenerator g(seed);
    std::vector<double> y(4000);
    for (double& v : y) v = g.standard_normal();
    const AllanCurve c = overlapping_allan(y, 1.0, at({1, 10, 100}));
    for (const AllanPoint& p : c.points) {
      const double truth = std::sqrt(1.0 / p.tau_s);
      covered += p.adev_lower <= truth && truth <= p.adev_upper;
      ++total;
    }
  }
  EXPECT_GE(covered, 0.925 * total);
  EXPECT_LE(covered, 0.975 * total);
}

TEST(AllanBatch, MatchesSingleChannelAndReadsTriadsInPlace) {
  sim::NormalGenerator g(3);
  std::vector<TriadSample> triad(5000);
  std::vector<double> axis1(triad.size());
  for (std::size_t i = 0; i < triad.size(); ++i) {
    triad[i].t_ns = static_cast<std::int64_t>(i) * 10'000'000;
    triad[i].v = Vec3(g.standard_normal(), 9.81 + 0.01 * g.standard_normal(), g.uniform());
    axis1[i] = triad[i].v.y();
  }
  const std::vector<AllanSeries> channels = {
      {{}, triad, 0}, {{}, triad, 1}, {{}, triad, 2}, {axis1, {}, -1}};
  const std::vector<AllanCurve> batch = overlapping_allan_batch(channels, 0.01, {}, 2);
  ASSERT_EQ(batch.size(), 4u);
  const AllanCurve single = overlapping_allan(axis1, 0.01);
  ASSERT_EQ(batch[1].points.size(), single.points.size());
  for (std::size_t i = 0; i < single.points.size(); ++i) {
    EXPECT_EQ(batch[1].points[i].avar, single.points[i].avar);
    EXPECT_EQ(batch[3].points[i].avar, single.points[i].avar);
  }
}

TEST(AllanErrors, BadInputIsRefusedWithAReason) {
  const std::vector<double> three = {1.0, 2.0, 3.0};
  EXPECT_THROW(overlapping_allan(three, 1.0), std::invalid_argument);
  EXPECT_THROW(overlapping_allan(std::vector<double>{}, 1.0), std::invalid_argument);
  std::vector<double> with_nan(100, 1.0);
  with_nan[57] = std::numeric_limits<double>::quiet_NaN();
  try {
    overlapping_allan(with_nan, 1.0);
    FAIL() << "NaN accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("sample 57"), std::string::npos) << e.what();
  }
  EXPECT_THROW(overlapping_allan(std::vector<double>(100, 1.0), 0.0), std::invalid_argument);
  EXPECT_THROW(overlapping_allan(std::vector<double>(100, 1.0), 1.0, at({30})),
               std::invalid_argument);  // m > N/4
  EXPECT_THROW(overlapping_allan(std::vector<double>(100, 1.0), 1.0, at({2, 2})),
               std::invalid_argument);
  AllanOptions bad;
  bad.points_per_decade = 0;
  EXPECT_THROW(overlapping_allan(std::vector<double>(100, 1.0), 1.0, bad), std::invalid_argument);
  // A constant series is a valid (zero) Allan deviation; identification refuses it.
  const AllanCurve flat = overlapping_allan(std::vector<double>(100, 4.2), 1.0);
  for (const AllanPoint& p : flat.points) EXPECT_EQ(p.adev, 0.0);
  std::vector<AllanSeries> channels = {{with_nan, {}, -1}};
  try {
    overlapping_allan_batch(channels, 1.0);
    FAIL() << "NaN accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("channel 0"), std::string::npos) << e.what();
  }
}

TEST(AllanStatistics, ChiSquaredQuantilesMatchTables) {
  // Abramowitz & Stegun Table 26.8 / standard χ² tables.
  EXPECT_NEAR(chi_squared_quantile(0.975, 1.0), 5.023886, 1e-5);
  EXPECT_NEAR(chi_squared_quantile(0.025, 1.0), 0.000982069, 1e-8);
  EXPECT_NEAR(chi_squared_quantile(0.025, 10.0), 3.246973, 1e-5);
  EXPECT_NEAR(chi_squared_quantile(0.975, 10.0), 20.483177, 1e-5);
  EXPECT_NEAR(chi_squared_quantile(0.5, 2.0), 2.0 * std::log(2.0), 1e-10);
  EXPECT_NEAR(chi_squared_quantile(0.95, 100.0), 124.342113, 1e-4);
  EXPECT_NEAR(chi_squared_quantile(0.05, 5.0), 1.145476, 1e-5);
  EXPECT_NEAR(chi_squared_quantile(0.95, 5.0), 11.070498, 1e-5);
  // Closed forms: ν = 2 is exponential, ν = 1 is a squared normal.
  EXPECT_NEAR(chi_squared_quantile(0.9, 2.0), -2.0 * std::log(0.1), 1e-10);
  EXPECT_NEAR(chi_squared_cdf(2.7, 1.0), std::erf(std::sqrt(2.7 / 2.0)), 1e-12);
  // Non-integer ν: the quantile inverts the distribution function.
  EXPECT_NEAR(chi_squared_cdf(chi_squared_quantile(0.05, 4.5), 4.5), 0.05, 1e-12);
  // Huge ν (ADEV at m = 1 of a 7 h record): close to the normal approximation.
  const double nu = 1.7e6;
  const double q = chi_squared_quantile(0.975, nu);
  EXPECT_NEAR((q - nu) / std::sqrt(2.0 * nu), 1.959964, 2e-3);
  EXPECT_NEAR(chi_squared_cdf(q, nu), 0.975, 1e-9);
}

TEST(AllanStatistics, EdfFormulas) {
  // White FM at m = 1 is ≈ (2/3) N, as the non-overlapping formula (same estimator at m = 1).
  EXPECT_NEAR(
      overlapping_allan_edf(PowerLawNoise::kWhiteFm, 1001, 1) / nonoverlapping_allan_edf(1000), 1.0,
      0.01);
  EXPECT_DOUBLE_EQ(nonoverlapping_allan_edf(2), 1.0);
  // Larger m, fewer degrees of freedom, for every type.
  for (PowerLawNoise t : {PowerLawNoise::kWhitePm, PowerLawNoise::kWhiteFm,
                          PowerLawNoise::kFlickerFm, PowerLawNoise::kRandomWalkFm}) {
    EXPECT_GT(overlapping_allan_edf(t, 10001, 10), overlapping_allan_edf(t, 10001, 1000));
    EXPECT_GE(overlapping_allan_edf(t, 10001, 2500), 1.0);
  }
  EXPECT_THROW(overlapping_allan_edf(PowerLawNoise::kWhiteFm, 10, 5), std::invalid_argument);
  const VarianceInterval ci = variance_interval(2.0, 10.0, 0.95);
  EXPECT_NEAR(ci.lower, 20.0 / 20.483177, 1e-5);
  EXPECT_NEAR(ci.upper, 20.0 / 3.246973, 1e-4);
}

}  // namespace
}  // namespace imurig::est
