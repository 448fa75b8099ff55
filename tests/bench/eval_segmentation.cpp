// Evaluation (not a test): segmentation against the walker's true events at
// every speed 0.4..1.8 m/s for healthy and hemiplegic (Lovett III, IV), >= 400
// true cycles per condition, with the Measure IMU noise.
// Usage: eval_segmentation [seed]
#include "../kinematics/walker_run.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>

using namespace bws;
using namespace bws::kinematics;

int main(int argc, char** argv) {
  const uint64_t seed = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 1;
  struct P {
    const char* name;
    subject::Profile p;
    subject::Lovett l;
  };
  const P profiles[] = {{"healthy", subject::Profile::Healthy, subject::Lovett::IV},
                        {"hemi-III", subject::Profile::Hemiplegic, subject::Lovett::III},
                        {"hemi-IV", subject::Profile::Hemiplegic, subject::Lovett::IV}};
  std::printf("%-9s %5s %6s %8s %8s %9s\n", "profile", "speed", "cycles", "found%", "false%", "HSmed_ms");
  bool all_ok = true;
  for (const P& pr : profiles) {
    for (int si = 0; si <= 7; ++si) {
      const double speed = (4 + 2 * si) / 10.0;  // exact decimals: 1.8 must not become 1.8000000000000003
      test::SegScore total;
      for (uint64_t run = 0; total.true_cycles < 400; ++run) {
        subject::WalkerConfig cfg;
        cfg.speed_mps = speed;
        cfg.profile = pr.p;
        cfg.severity = pr.l;
        const auto r = test::run_walker(cfg, test::measure_noise(), seed * 1000 + run, 120.0);
        const auto sc = test::score(r, cfg.stand_s + 3.0);
        total.true_cycles += sc.true_cycles;
        total.found += sc.found;
        total.detected += sc.detected;
        total.false_boundaries += sc.false_boundaries;
        total.hs_err_s.insert(total.hs_err_s.end(), sc.hs_err_s.begin(), sc.hs_err_s.end());
      }
      auto& hs = total.hs_err_s;
      std::nth_element(hs.begin(), hs.begin() + hs.size() / 2, hs.end());
      const double found = 100.0 * total.found / total.true_cycles;
      const double fals = 100.0 * total.false_boundaries / std::max(1, total.detected);
      const double hs_ms = 1000.0 * hs[hs.size() / 2];
      const bool ok = found >= 99.5 && fals <= 0.5 && hs_ms <= 20.0;
      all_ok = all_ok && ok;
      std::printf("%-9s %5.1f %6d %8.2f %8.2f %9.1f %s\n", pr.name, speed, total.true_cycles, found, fals, hs_ms,
                  ok ? "" : "  <- misses target");
    }
  }
  std::printf("targets: found >= 99.5 %%, false <= 0.5 %%, median heel-strike error <= 20 ms: %s\n",
              all_ok ? "all met" : "NOT all met");
  return 0;
}
