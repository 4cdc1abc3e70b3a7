// Uniform random numbers that are the same on every standard library: std::uniform_real_
// distribution's algorithm is unspecified, so seeded simulations and fault injection draw their
// uniforms here (docs/conventions.md, "Randomness").
#pragma once

#include <random>

namespace imurig {

/// Uniform in [0, 1) from the top 53 bits of one draw.
inline double uniform01(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

}  // namespace imurig
