#pragma once
/// A small, portable random generator (xoshiro256**, seeded through
/// splitmix64) with its own uniform and normal draws, so that a seed gives the
/// same numbers with every compiler and standard library. Each trial owns one.
#include <cstdint>
#include <vector>

namespace wsmoe {

class Rng {
 public:
  explicit Rng(std::uint64_t seed);

  /// The next 64 random bits.
  std::uint64_t next_u64();
  /// Uniform in [0, 1) with 53 random bits.
  double uniform();
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi);
  /// Uniform integer in [0, n), n > 0, without modulo bias.
  std::uint64_t below(std::uint64_t n);
  /// Standard normal draw (Box–Muller, both values used).
  double normal();
  /// A uniformly random permutation of 0..n-1 (Fisher–Yates).
  std::vector<int> permutation(int n);

 private:
  std::uint64_t state_[4];
  double spare_normal_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace wsmoe
