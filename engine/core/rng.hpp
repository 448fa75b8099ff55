#pragma once
// The one source of randomness. A seed is always passed in explicitly; there is
// no global random state. The engine (SplitMix64 seeding a xoshiro256**) and the
// normal sampler (Box-Muller on raw 53-bit uniforms) are written out here rather
// than taken from <random>, whose distributions differ between standard
// libraries: the same seed must give the same bytes on every build.

#include <array>
#include <cstdint>

namespace bws {

class Rng {
 public:
  explicit Rng(uint64_t seed);
  // An independent stream derived from this generator's seed and a label, so
  // that adding draws to one component does not shift another's sequence.
  Rng fork(uint64_t stream) const;

  uint64_t next_u64();
  double uniform();                       // [0, 1)
  double uniform(double lo, double hi);   // [lo, hi)
  double normal();                        // N(0, 1)
  double normal(double mean, double sd) { return mean + sd * normal(); }
  uint64_t seed() const { return seed_; }

 private:
  uint64_t seed_;
  std::array<uint64_t, 4> s_{};
  bool have_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace bws
