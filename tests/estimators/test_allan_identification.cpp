// Identification of the noise terms: a synthetic record in which each of Q, N, B, K and R
// dominates at least a decade of 0.01–6300 s (20 seeds: values and interval coverage), the
// `paper` profile's 7 h static record (closed loop with the simulator), windows and bad input.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <thread>
#include <vector>

#include "estimators/allan_deviation.hpp"
#include "estimators/allan_identification.hpp"
#include "estimators/sensor_noise.hpp"
#include "rig/sim/sim_profiles.hpp"
#include "rig/sim/static_record.hpp"
#include "test_allan_support.hpp"

namespace imurig::est {
namespace {

// Crossovers at 0.105 s (Q/N), 1.1 s (N/B), 11.5 s (B/K) and 120 s (K/R), so that Q, N, B and
// K each hold just over a decade and the ramp the remaining 1.7 decades up to 6300 s (a ramp is
// read against the random walk under it, whose scatter falls as √(τ_KR/τ)). From N = 1e-3 u/√s:
//   3Q²/τ² = N²/τ at τ_QN → Q = N √(τ_QN/3),
//   N²/τ = (2 ln2/π) B² at τ_NB → B = N / √(τ_NB · 2 ln2/π),
//   (2 ln2/π) B² = K² τ / 3 at τ_BK → K = B √(3 (2 ln2/π) / τ_BK),
//   K² τ / 3 = R² τ² / 2 at τ_KR → R = K √(2 / (3 τ_KR)).
test::FiveTerms five_terms() {
  constexpr double kTwoLn2OverPi = 0.44127188739823546;
  constexpr double kTauQn = 0.105, kTauNb = 1.1, kTauBk = 11.5, kTauKr = 120.0;
  test::FiveTerms d;
  d.n = 1e-3;
  d.q = d.n * std::sqrt(kTauQn / 3.0);
  d.b = d.n / std::sqrt(kTauNb * kTwoLn2OverPi);
  d.k = d.b * std::sqrt(3.0 * kTwoLn2OverPi / kTauBk);
  d.r = d.k * std::sqrt(2.0 / (3.0 * kTauKr));
  return d;
}

std::array<double, kNoiseTermCount> truth_of(const test::FiveTerms& d) {
  return {d.q, d.n, d.b, d.k, d.r};
}

TEST(AllanIdentification, DesignHasEveryTermDominatingADecade) {
  const std::array<double, kNoiseTermCount> truth = truth_of(five_terms());
  for (NoiseTerm t : kNoiseTerms) {
    // Range of log10 τ in [0.01, 6300] where the term holds the largest share.
    double first = std::numeric_limits<double>::quiet_NaN();
    double last = first;
    for (double lt = -2.0; lt <= std::log10(6300.0); lt += 0.001) {
      const double tau = std::pow(10.0, lt);
      NoiseTerm top = t;
      double best = -1.0;
      for (NoiseTerm u : kNoiseTerms) {
        const double v = truth[term_index(u)] * truth[term_index(u)] * avar_basis(u, tau);
        if (v > best) {
          best = v;
          top = u;
        }
      }
      if (top == t) {
        if (std::isnan(first)) first = lt;
        last = lt;
      }
    }
    EXPECT_GE(last - first, 1.0) << to_string(t);
  }
}

TEST(AllanIdentification, FlickerGeneratorGivesTheFlatLevel) {
  test::FiveTerms d;
  d.b = 1e-3;
  const AllanCurve c = overlapping_allan(test::five_term_record(d, 11), d.tau0_s);
  for (const AllanPoint& p : c.points) {
    if (p.tau_s < 0.1 || p.tau_s > 300.0) continue;
    EXPECT_NEAR(p.adev / (kBiasInstabilityFactor * d.b), 1.0, 0.05) << "tau " << p.tau_s;
  }
}

struct SeedResult {
  std::array<double, kNoiseTermCount> ratio{};  // estimate / truth
  std::array<bool, kNoiseTermCount> covered{};
  std::array<bool, kNoiseTermCount> identified{};
  NoiseIdentification id;
};

SeedResult run_seed(const test::FiveTerms& d, std::uint64_t seed) {
  const AllanCurve curve = overlapping_allan(test::five_term_record(d, seed), d.tau0_s);
  SeedResult r;
  r.id = identify_noise_terms(curve);
  const std::array<double, kNoiseTermCount> truth = truth_of(d);
  for (NoiseTerm t : kNoiseTerms) {
    const std::size_t j = term_index(t);
    const TermEstimate& e = r.id[t];
    r.identified[j] = e.status == TermStatus::kIdentified;
    r.ratio[j] = e.value / truth[j];
    r.covered[j] = e.lower <= truth[j] && truth[j] <= e.upper;
  }
  return r;
}

TEST(AllanIdentification, FiveTermsOverTwentySeeds) {
  const test::FiveTerms d = five_terms();
  constexpr int kSeeds = 20;
  std::vector<SeedResult> results(kSeeds);
  // Two workers: each seed is independent (its own streams), the results deterministic.
  std::thread other([&] {
    for (int s = 1; s < kSeeds; s += 2)
      results[static_cast<std::size_t>(s)] = run_seed(d, 1000 + s);
  });
  for (int s = 0; s < kSeeds; s += 2) results[static_cast<std::size_t>(s)] = run_seed(d, 1000 + s);
  other.join();

  std::array<int, kNoiseTermCount> covered{};
  for (int s = 0; s < kSeeds; ++s) {
    const SeedResult& r = results[static_cast<std::size_t>(s)];
    for (NoiseTerm t : kNoiseTerms) {
      const std::size_t j = term_index(t);
      ASSERT_TRUE(r.identified[j]) << to_string(t) << " seed " << s;
      const double tol = t == NoiseTerm::kRandomWalk ? 0.02 : 0.25;
      EXPECT_NEAR(r.ratio[j], 1.0, tol) << to_string(t) << " seed " << s;
      covered[j] += r.covered[j];
      // The window's free slope is the term's slope.
      EXPECT_NEAR(r.id[t].slope, adev_slope(t), 0.2) << to_string(t) << " seed " << s;
    }
  }
  for (NoiseTerm t : kNoiseTerms) {
    EXPECT_GE(covered[term_index(t)], 17) << to_string(t) << ": 95 % interval held the truth in "
                                          << covered[term_index(t)] << " of " << kSeeds;
  }
  // The windows lie where the synthetic record makes each term dominate (crossovers at 0.105,
  // 1.1, 11.5 and 120 s; docs/noise.md, §2).
  const NoiseIdentification& id = results[0].id;
  EXPECT_LT(id[NoiseTerm::kQuantization].window.upper_s, 0.15);
  EXPECT_GT(id[NoiseTerm::kRandomWalk].window.lower_s, 0.07);
  EXPECT_LT(id[NoiseTerm::kRandomWalk].window.upper_s, 1.5);
  EXPECT_GT(id[NoiseTerm::kRateRamp].window.lower_s, 60.0);
  EXPECT_LT(id.residual, 0.1);
}

TEST(AllanIdentification, PaperProfileSevenHoursClosesTheLoop) {
  // The simulator's `paper` sensor at rest for 7 h at 100 Hz: the register rounding adds
  // LSB²Δt/12 to N², the random walk K is the profile's.
  const sim::SimConfig config = sim::make_sim_config(sim::SimProfile::kPaper);
  const ImuRecording rec = sim::simulate_static_record(config, 7.0 * 3600.0, 5);
  ASSERT_EQ(rec.gyr.size(), 2'520'000u);
  const std::vector<AllanSeries> channels = {{{}, rec.gyr, 0}, {{}, rec.gyr, 1}, {{}, rec.gyr, 2},
                                             {{}, rec.acc, 0}, {{}, rec.acc, 1}, {{}, rec.acc, 2}};
  const std::vector<AllanCurve> curves = overlapping_allan_batch(channels, kImuSamplePeriodS);
  const NoiseDensities paper = paper_noise();
  for (int a = 0; a < 3; ++a) {
    const NoiseIdentification g = identify_noise_terms(curves[static_cast<std::size_t>(a)]);
    const double n_gyro = std::sqrt(std::pow(paper.gyro_white[a], 2) +
                                    kGyroLsbRadS * kGyroLsbRadS * kImuSamplePeriodS / 12.0);
    ASSERT_EQ(g[NoiseTerm::kRandomWalk].status, TermStatus::kIdentified);
    EXPECT_NEAR(g[NoiseTerm::kRandomWalk].value / n_gyro, 1.0, 0.02) << "gyro axis " << a;
    ASSERT_EQ(g[NoiseTerm::kRateRandomWalk].status, TermStatus::kIdentified) << "gyro axis " << a;
    EXPECT_NEAR(g[NoiseTerm::kRateRandomWalk].value / paper.gyro_bias_walk[a], 1.0, 0.30)
        << "gyro axis " << a;
    // Nothing else is simulated: no other term is claimed.
    EXPECT_NE(g[NoiseTerm::kQuantization].status, TermStatus::kIdentified) << a;
    EXPECT_NE(g[NoiseTerm::kRateRamp].status, TermStatus::kIdentified) << a;

    const NoiseIdentification acc = identify_noise_terms(curves[static_cast<std::size_t>(3 + a)]);
    const double n_acc = std::sqrt(std::pow(paper.acc_white[a], 2) +
                                   kAccLsbMps2 * kAccLsbMps2 * kImuSamplePeriodS / 12.0);
    EXPECT_NEAR(acc[NoiseTerm::kRandomWalk].value / n_acc, 1.0, 0.02) << "acc axis " << a;
    EXPECT_NE(acc[NoiseTerm::kRateRandomWalk].status, TermStatus::kIdentified) << a;
  }
}

TEST(AllanIdentification, GivenWindowAndDisabledTerms) {
  test::FiveTerms d;
  d.tau0_s = 0.1;
  d.duration_s = 20000.0;
  d.n = 1e-3;
  d.k = 1e-5;
  const AllanCurve c = overlapping_allan(test::five_term_record(d, 3), d.tau0_s);
  IdentifyOptions o;
  o.windows[term_index(NoiseTerm::kRandomWalk)] = TauWindow{0.5, 5.0};
  o.enabled[term_index(NoiseTerm::kRateRamp)] = false;
  const NoiseIdentification id = identify_noise_terms(c, o);
  const TermEstimate& n = id[NoiseTerm::kRandomWalk];
  EXPECT_TRUE(n.window_given);
  EXPECT_GE(n.window.lower_s, 0.5);
  EXPECT_LE(n.window.upper_s, 5.0);
  EXPECT_NEAR(n.value / d.n, 1.0, 0.03);
  EXPECT_EQ(id[NoiseTerm::kRateRamp].status, TermStatus::kDisabled);
  EXPECT_EQ(id[NoiseTerm::kRateRandomWalk].status, TermStatus::kIdentified);
  EXPECT_NEAR(id[NoiseTerm::kRateRandomWalk].value / d.k, 1.0, 0.3);
  // Absent terms are bounded from above, not claimed.
  const TermEstimate& q = id[NoiseTerm::kQuantization];
  EXPECT_EQ(q.status, TermStatus::kUpperBound);
  EXPECT_EQ(q.lower, 0.0);
  EXPECT_GT(q.value, 0.0);
  // The model reproduces the curve (to the scatter of the long-τ points, ±35 % at ν ≈ 4).
  EXPECT_LT(id.residual, 0.2);
  EXPECT_GT(id.model_avar(10.0), 0.0);
}

TEST(AllanIdentification, BadInputIsRefused) {
  // A constant series: the Allan deviation is zero everywhere.
  const AllanCurve flat = overlapping_allan(std::vector<double>(1000, 3.0), 1.0);
  try {
    identify_noise_terms(flat);
    FAIL() << "constant series accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("constant"), std::string::npos) << e.what();
  }
  // Too short: fewer than 3 τ values.
  std::vector<double> short_series = {1.0, 2.0, 0.5, 1.5, 0.2, 0.9, 1.1, 0.3};
  const AllanCurve tiny = overlapping_allan(short_series, 1.0);
  EXPECT_LT(tiny.points.size(), 3u);
  EXPECT_THROW(identify_noise_terms(tiny), std::invalid_argument);
  // Non-finite curve values.
  sim::NormalGenerator g(1);
  std::vector<double> y(4000);
  for (double& v : y) v = g.standard_normal();
  AllanCurve broken = overlapping_allan(y, 1.0);
  broken.points[3].avar = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(identify_noise_terms(broken), std::invalid_argument);
  // A window outside the curve, an inverted window, bad options.
  const AllanCurve ok = overlapping_allan(y, 1.0);
  IdentifyOptions o;
  o.windows[term_index(NoiseTerm::kRateRamp)] = TauWindow{1e5, 1e6};
  EXPECT_THROW(identify_noise_terms(ok, o), std::invalid_argument);
  o.windows[term_index(NoiseTerm::kRateRamp)] = TauWindow{10.0, 1.0};
  EXPECT_THROW(identify_noise_terms(ok, o), std::invalid_argument);
  IdentifyOptions bad;
  bad.dominance = 0.0;
  EXPECT_THROW(identify_noise_terms(ok, bad), std::invalid_argument);
  // White noise alone: N only.
  const NoiseIdentification w = identify_noise_terms(ok);
  EXPECT_EQ(w[NoiseTerm::kRandomWalk].status, TermStatus::kIdentified);
  EXPECT_NEAR(w[NoiseTerm::kRandomWalk].value, 1.0, 0.05);
}

}  // namespace
}  // namespace imurig::est
