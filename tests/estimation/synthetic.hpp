#pragma once
// Synthetic cycle pairs for the estimation tests: a known smooth function of
// the inputs (so the network has something learnable), drawn from a seeded
// bws::Rng. Each subject gets its own leg ratio and phase offset.
#include "core/rng.hpp"
#include "estimation/dataset.hpp"
#include "estimation/linear_baseline.hpp"
#include "estimation/model.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>

namespace bws::estimation::test {

// An untrained model with plausible normalisation: Gaussian weights (sd
// init_sd) from Rng(seed), inputs and outputs scaled like real cycles.
inline LstmModel random_model(uint64_t seed, LstmArchitecture arch = {}, float init_sd = 0.1f) {
  LstmModel m = LstmModel::zeros(arch);
  Rng r(seed);
  m.init_gaussian(r, init_sd);
  m.in_mean = {0.52f, 1.1f, 10.0f, 30.0f};
  m.in_sd = {0.02f, 0.45f, 15.0f, 20.0f};
  m.out_mean = {0.53f};
  m.out_sd = {0.01f};
  m.speed_min_mps = 0.4f;
  m.speed_max_mps = 1.8f;
  return m;
}

inline Dataset synthetic_dataset(int subjects, int pairs_per_subject, uint64_t seed) {
  Dataset d;
  d.header_json = R"({"generator":"tests/estimation synthetic"})";
  Rng rng(seed);
  constexpr double kPi = 3.14159265358979323846;
  for (int s = 0; s < subjects; ++s) {
    const double ratio = rng.uniform(0.50, 0.55), height = rng.uniform(1.55, 1.90);
    for (int k = 0; k < pairs_per_subject; ++k) {
      CyclePair p;
      p.subject = s;
      p.cycle = k;
      p.speed_mps = static_cast<float>(0.4 + 0.2 * rng.uniform(0.0, 7.0));
      p.height_m = static_cast<float>(height);
      p.leg_ratio = static_cast<float>(ratio);
      p.duration_s = p.next_duration_s = 1.1f;
      const double amp = rng.uniform(0.8, 1.2), ph = rng.uniform(-0.2, 0.2);
      for (int i = 0; i < kCyclePoints; ++i) {
        const double u = 2 * kPi * i / kCyclePoints;
        p.hip_flexion_deg[static_cast<size_t>(i)] = static_cast<float>(amp * (10 + 25 * std::cos(u + ph)));
        p.knee_flexion_deg[static_cast<size_t>(i)] = static_cast<float>(amp * (30 - 28 * std::cos(2 * u + ph)));
        // CoM/height: leg-ratio offset, a speed-scaled double bump, driven by
        // the same phase so it is predictable from the inputs.
        p.com_next[static_cast<size_t>(i)] = static_cast<float>(
            ratio * 0.98 + 0.012 * p.speed_mps * amp * std::cos(2 * u + ph) + 0.003 * std::sin(u + ph));
      }
      d.pairs.push_back(p);
    }
  }
  return d;
}

// m with a linear skip path fitted (ridge) on all of d's pairs.
inline LstmModel with_skip(LstmModel m, const Dataset& d) {
  m.skip = LinearBaseline::fit(d.pairs).to_skip();
  return m;
}

// A file name in the temp directory that no other test (ctest runs them in
// parallel, each in its own process) uses: the running test's name and the
// process id are part of it.
inline std::string temp_path(const std::string& name) {
  const ::testing::TestInfo* t = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string test_name = t ? std::string(t->test_suite_name()) + "." + t->name() : "no_test";
  std::replace(test_name.begin(), test_name.end(), '/', '_');  // parameterised tests: Suite/Name/0
  return std::string(::testing::TempDir()) + "bws_est_" + test_name + "_" + std::to_string(::getpid()) + "_" + name;
}

}  // namespace bws::estimation::test
