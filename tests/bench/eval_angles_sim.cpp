// Evaluation (not a test): joint-angle RMSE against the walker's truth with
// 0.5 deg RMS white noise, 5 deg random-axis misalignment per sensor and
// 0.5 deg/min drift; static calibration alone and with the functional
// (Ceres) calibration, plus a standing pose with offsets (thigh externally
// rotated 8 deg, knee flexed 5 deg) where the standing pose misleads.
// Usage: eval_angles_sim [seed]
#include "../kinematics/walker_run.hpp"

#include <cstdio>
#include <cstdlib>

using namespace bws;
using namespace bws::kinematics;

namespace {
struct Err {
  double hip = 0, knee = 0, knee_add = 0;
  long n = 0;
};
void accumulate(const test::WalkerRun& r, double t_from, Err& e) {
  for (size_t i = 0; i < r.t.size(); ++i) {
    if (r.t[i] < t_from) continue;
    for (int k = 0; k < 2; ++k) {
      e.hip += std::pow(deg(r.angles[i].angles.hip[k].flexion - r.truth[i].hip[k].flexion), 2);
      e.knee += std::pow(deg(r.angles[i].angles.knee[k].flexion - r.truth[i].knee[k].flexion), 2);
      e.knee_add += std::pow(deg(r.angles[i].angles.knee[k].adduction - r.truth[i].knee[k].adduction), 2);
      ++e.n;
    }
  }
}
}  // namespace

int main(int argc, char** argv) {
  const uint64_t seed = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 1;
  std::printf("%-22s %-10s %5s %10s %10s %12s\n", "standing pose", "calib", "speed", "hip_deg", "knee_deg", "knee_add_deg");
  for (int pose = 0; pose < 2; ++pose) {
    for (int functional = 0; functional < 2; ++functional) {
      for (double speed : {0.4, 1.0, 1.8}) {
        Err e;
        for (uint64_t run = 0; run < 5; ++run) {
          subject::WalkerConfig cfg;
          cfg.speed_mps = speed;
          if (pose == 1) {
            for (int k = 0; k < 2; ++k) {
              cfg.standing.offset.hip[k].rotation = rad(-8.0);
              cfg.standing.offset.knee[k].flexion = rad(5.0);
            }
          }
          const auto r = test::run_walker(cfg, test::measure_noise(), seed * 100 + run, 60.0, functional == 1);
          accumulate(r, cfg.stand_s + 3.0, e);
        }
        std::printf("%-22s %-10s %5.1f %10.3f %10.3f %12.3f\n", pose ? "thigh ext 8, knee 5" : "neutral",
                    functional ? "+functional" : "static", speed, std::sqrt(e.hip / e.n), std::sqrt(e.knee / e.n),
                    std::sqrt(e.knee_add / e.n));
      }
    }
  }
  std::printf("targets (neutral pose): hip flexion RMSE <= 0.5 deg, knee <= 1.0 deg\n");
  return 0;
}
