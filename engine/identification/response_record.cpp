#include "identification/response_record.hpp"

#include "core/error.hpp"

#include <cmath>
#include <sstream>

namespace bws::identification {
namespace {

[[noreturn]] void fail(const ResponseRecord& r, const std::string& what) {
  throw Error("identification record '" + r.name + "': " + what);
}

void check_array(const ResponseRecord& r, const char* key, const std::vector<double>& a) {
  if (a.size() != r.t_s.size()) {
    std::ostringstream os;
    os << key << " has " << a.size() << " samples, t_s has " << r.t_s.size();
    fail(r, os.str());
  }
  for (size_t i = 0; i < a.size(); ++i) {
    if (!std::isfinite(a[i])) {
      std::ostringstream os;
      os << key << "[" << i << "] (" << a[i] << ") is not finite";
      fail(r, os.str());
    }
  }
}

}  // namespace

void validate(const ResponseRecord& r) {
  const size_t n = r.t_s.size();
  if (n < kMinRecordSamples) {
    std::ostringstream os;
    os << "too short: " << n << " samples, need at least " << kMinRecordSamples;
    fail(r, os.str());
  }
  check_array(r, "t_s", r.t_s);
  check_array(r, "commanded_position_m", r.commanded_position_m);
  check_array(r, "commanded_velocity_mps", r.commanded_velocity_mps);
  check_array(r, "measured_position_m", r.measured_position_m);
  check_array(r, "measured_force_n", r.measured_force_n);
  if (!r.pelvis_height_m.empty()) check_array(r, "pelvis_height_m", r.pelvis_height_m);
  for (size_t i = 1; i < n; ++i) {
    if (!(r.t_s[i] > r.t_s[i - 1])) {
      std::ostringstream os;
      os << "time is not increasing: t_s[" << i << "] (" << r.t_s[i] << ") after t_s[" << i - 1 << "] ("
         << r.t_s[i - 1] << ")";
      fail(r, os.str());
    }
  }
  const double dt = r.dt_s();
  if (!(dt >= kMinSampleStepS && dt <= kMaxSampleStepS)) {
    std::ostringstream os;
    os << "sampling step " << dt << " s is outside " << kMinSampleStepS << " .. " << kMaxSampleStepS
       << " s (records of 10 Hz to 10 kHz)";
    fail(r, os.str());
  }
  for (size_t i = 1; i < n; ++i) {
    const double step = r.t_s[i] - r.t_s[i - 1];
    if (std::fabs(step - dt) > 0.01 * dt) {
      std::ostringstream os;
      os << "sampling is not uniform: t_s[" << i << "] - t_s[" << i - 1 << "] = " << step << " s, mean step " << dt
         << " s";
      fail(r, os.str());
    }
  }
  if (r.t_s.back() - r.t_s.front() < 0.5) {
    std::ostringstream os;
    os << "too short: " << r.t_s.back() - r.t_s.front() << " s, need at least 0.5 s";
    fail(r, os.str());
  }
}

}  // namespace bws::identification
