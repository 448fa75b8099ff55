#pragma once
// One recorded lift response for system identification: a step or a sine
// sweep, sampled uniformly (e.g. at the 1 kHz control rate).
//
// At sample i (time t_s[i]) the record holds the CSP target sent then
// (commanded position and velocity feed-forward), the encoder position and the
// load-cell force read then, and, if a pelvis measurement exists, the pelvis
// height; an empty pelvis_height_m means "assume the standing subject's pelvis
// does not move" (docs/identification.md says what that costs). The record must
// start at rest: the first 50 ms of command constant.

#include <string>
#include <vector>

namespace bws::identification {

struct ResponseRecord {
  std::string name = "record";               // names the record in error messages
  std::vector<double> t_s;                   // uniform, increasing [s]
  std::vector<double> commanded_position_m;  // CSP target [m]
  std::vector<double> commanded_velocity_mps;  // CSP velocity feed-forward [m/s]
  std::vector<double> measured_position_m;   // encoder [m]
  std::vector<double> measured_force_n;      // load cell [N]
  std::vector<double> pelvis_height_m;       // optional: empty = assumed constant [m]

  double dt_s() const { return t_s.size() > 1 ? (t_s.back() - t_s.front()) / static_cast<double>(t_s.size() - 1) : 0.0; }
};

inline constexpr size_t kMinRecordSamples = 500;
inline constexpr double kMinSampleStepS = 1e-4;  // 10 kHz
inline constexpr double kMaxSampleStepS = 0.1;   // 10 Hz

// Throws bws::Error naming the record, the array and the bad index/value: too
// short (fewer than kMinRecordSamples or under 0.5 s), arrays of different
// lengths, a non-finite sample, time not increasing, non-uniform sampling
// (a step more than 1 % off the mean).
void validate(const ResponseRecord& record);

}  // namespace bws::identification
