// eval/random.h: deterministic random numbers for the simulator.
// Contract: for a given seed every function returns the same sequence on every platform and
// standard library (std::mt19937_64 is fully specified; the distributions here are our own,
// built from its 64-bit outputs with exact integer and IEEE arithmetic only).
// Thread safety: a Random belongs to one thread.
#pragma once

#include <cstddef>
#include <cstdint>
#include <random>
#include <vector>

namespace lost3dsg::sim {

//! Mixes a seed with stream identifiers (splitmix64): independent streams for independent
//! concerns, so that changing one noise rate does not reshuffle the world or the camera path.
std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t stream, std::uint64_t a = 0,
                          std::uint64_t b = 0);

class Random {
 public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}

  //! Uniform in [0, 1), 53 random bits.
  double uniform();
  //! Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  //! Uniform integer in [0, n); n must be > 0. Unbiased (rejection).
  std::size_t index(std::size_t n);
  //! True with probability p (p <= 0: never, p >= 1: always).
  bool chance(double p) { return uniform() < p; }
  //! Approximately normal (Irwin-Hall sum of 12 uniforms): mean, standard deviation exact,
  //! tails cut at 6 sd; uses additions only, hence bit-identical everywhere.
  double normal(double mean, double sd);

  template <typename T>
  const T& pick(const std::vector<T>& values) {
    return values[index(values.size())];
  }
  template <typename T>
  void shuffle(std::vector<T>& values) {
    for (std::size_t i = values.size(); i > 1; --i) std::swap(values[i - 1], values[index(i)]);
  }

 private:
  std::mt19937_64 engine_;
};

}  // namespace lost3dsg::sim
