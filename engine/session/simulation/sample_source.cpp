#include "session/simulation/sample_source.hpp"

#include "core/rng.hpp"

#include <algorithm>

namespace bws::session {

// The seeds are the ones simulate.cpp always used (forks 1 and 2 of the
// session seed), so sessions recorded before the source existed replay the same.
WalkerSource::WalkerSource(const subject::WalkerConfig& walker, const MountingConfig& mounting,
                           const subject::ImuErrorModel& imu, uint64_t seed)
    : walker_(walker, Rng(seed).fork(1).next_u64()), imu_(mounting, imu, Rng(seed).fork(2).next_u64()) {}

bool WalkerSource::next(double, SourceSample& out) {
  const subject::WalkerSample& s = walker_.step();
  out.walker = &s;
  out.imu = &imu_.measure(s);
  out.has_truth = true;
  out.has_foot = true;
  return true;
}

// 0.4 .. 1.8 m/s is the walker's range; below it the virtual subject keeps 0.4.
void WalkerSource::request_speed(double speed_mps) {
  const double v = std::clamp(speed_mps, 0.4, 1.8);
  if (v != walker_.config().speed_mps) walker_.set_speed(v);
}

}  // namespace bws::session
