// The project's own normal generator: std::normal_distribution differs between standard
// libraries, so seeded simulations use this one to be bit-exact everywhere (conventions
// §Randomness).
#pragma once

#include <cstdint>
#include <random>

namespace imurig::sim {

class NormalGenerator {
 public:
  explicit NormalGenerator(std::uint64_t seed) : engine_(seed) {}

  /// Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

  /// Standard normal N(0, 1) by Marsaglia's polar method; the second value is kept for the
  /// next call, so the stream depends only on the seed and the number of calls.
  double standard_normal();

  double normal(double mean, double sigma) { return mean + sigma * standard_normal(); }

  std::mt19937_64& engine() { return engine_; }

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

/// Derives independent stream seeds from one run seed (SplitMix64), so each noise source has its
/// own generator and adding a source never shifts the others' streams.
std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t stream);

}  // namespace imurig::sim
