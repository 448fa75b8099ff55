#pragma once
// Gait events and cycles, online (sample by sample, allocation-free). The
// offline path runs the very same online segmenter over a whole recording, so
// both give identical events and cycles by construction (and a test checks it).
//
// Inputs : AngleSample per sample (kinematics/angles.hpp), uniform rate.
// Outputs: per push, the events detected and the cycles finished:
//   * hip-flexion peak per side: a causal Savitzky-Golay filter (quadratic,
//     2M+1 samples, centred, so it only delays detection by M samples and
//     does not shift event times) smooths hip flexion; a peak is the maximum
//     between a rise of at least max(4 deg, 40 % of the last range) and a
//     fall of max(2 deg, 20 % of the last range) (hysteresis), at least
//     refractory_s after the previous one; its time is refined by a parabola
//     through the smoothed samples around the maximum. The side's cycle index
//     rises by one at each peak, counting from 0 (-1 before the first).
//   * heel strike and toe-off from the shank's sagittal angular velocity
//     (Aminian et al. 2002, Salarian et al. 2004): mid-swing shows a large
//     positive peak; heel strike lies between the zero crossing after it and
//     the first minimum after that (hs_fraction), toe-off is the minimum just
//     before the next swing.
//   * a cycle runs from one hip peak to the next; it is resampled to 100
//     points (phase 0, 0.01, ..., 0.99) of all six angles of that side, with
//     duration, ranges of motion and the stance % of the latest complete
//     heel-strike-to-heel-strike stride.
// An invalid joint sample holds the last valid value and is counted in the
// cycle (n_invalid_samples), so a dropout never shifts an event silently.

#include "core/rotation.hpp"
#include "kinematics/angles.hpp"

#include <array>
#include <cstdint>
#include <vector>

namespace bws::kinematics {

enum class EventKind : uint8_t { HeelStrike, ToeOff, HipPeak };
const char* event_name(EventKind k);

struct GaitEventRecord {
  EventKind kind = EventKind::HipPeak;
  Side side = Side::Right;
  double t_s = 0.0;  // event time, sub-sample
  int cycle = -1;    // that side's hip-peak cycle index at the event
};

inline constexpr int kCyclePoints = 100;
using CycleCurve = std::array<double, kCyclePoints>;

struct GaitCycle {
  Side side = Side::Right;
  int index = 0;           // cycle index (0 = first complete peak-to-peak cycle)
  double t_start_s = 0.0;  // hip peak opening the cycle
  double t_end_s = 0.0;    // next hip peak
  double duration_s = 0.0;
  double stance_pct = 0.0;  // of the latest complete HS->HS stride; NaN if none yet
  double hip_rom_rad = 0.0, knee_rom_rad = 0.0;
  int n_invalid_samples = 0;
  CycleCurve hip_flexion{}, knee_flexion{}, hip_adduction{}, hip_rotation{}, knee_adduction{}, knee_rotation{};
};

struct SegmenterOptions {
  int smooth_half_width = 8;  // M of the Savitzky-Golay window (2M+1 samples)
  double min_rise_rad = rad(4.0), rise_fraction = 0.4;
  double min_drop_rad = rad(2.0), drop_fraction = 0.2;
  double refractory_s = 0.4;
  double min_swing_rate_rad_s = 0.8, swing_fraction = 0.35;  // swing onset threshold
  double hs_rise_rad_s = 0.3;                                 // hysteresis of the HS minimum
  // Heel strike between the terminal-swing zero crossing of the shank rate
  // (shank most forward) and the following minimum (Salarian's HS), at this
  // fraction. 0.4 is this project's fit to the virtual walker's contact
  // model, not a published value (docs/kinematics.md).
  double hs_fraction = 0.4;
  double to_search_s = 0.35;  // the pre-swing minimum is sought within this before swing onset
  // Toe-off between the pre-swing minimum of the shank rate (Aminian's and
  // Salarian's toe-off) and the upward zero crossing after it (the shank
  // starts to swing forward), at this fraction; 0 is the published rule.
  double to_fraction = 0.4;
  double max_cycle_s = 5.0;                                   // longer cycles are not emitted
};

class GaitSegmenter {
 public:
  static constexpr int kMaxEventsPerPush = 8;
  explicit GaitSegmenter(double rate_hz, const SegmenterOptions& opt = {});
  const SegmenterOptions& options() const { return opt_; }

  void push(const AngleSample& s);  // no heap allocation

  int n_events() const { return n_events_; }  // events detected by the last push
  const GaitEventRecord& event(int i) const { return events_[i]; }
  int n_cycles() const { return n_cycles_; }  // cycles finished by the last push
  const GaitCycle& cycle(int i) const { return cycles_[i]; }
  int cycle_index(Side side) const { return side_[index(side)].peaks - 1; }

 private:
  static constexpr int kSmoothCap = 32;
  static constexpr int kRecentCap = 128;
  static constexpr int kRawCap = 1024;
  struct Raw {
    double t;
    JointAngles hip, knee;
    bool valid;
  };
  struct SideState {
    // Held inputs.
    JointAngles hip{}, knee{};
    bool have_hip = false;
    Eigen::Quaterniond last_shank = Eigen::Quaterniond::Identity();
    bool have_shank = false;
    double shank_angle = 0.0;  // integrated sagittal rotation (drifts; only its slope is used)
    // Smoothing window (time, hip flexion, shank angle).
    std::array<double, kSmoothCap> st{}, sh{}, ss{};
    long n = 0;
    // Hip peak detector.
    bool seek_max = false;
    double ext_val = 1e300, ext_t = 0, y_left = 0, y_right = 0;
    bool right_pending = false;
    double last_h = 0, range = 0, trough = 0, last_peak_t = -1e300;
    int peaks = 0;
    // Foot events.
    enum class Foot : uint8_t { Stance, Swing, SeekHs } foot = Foot::Stance;
    double swing_peak = 0, w_zero_t = 0, w_min = 0, w_min_t = 0, w_left = 0, w_right = 0, last_w = 0;
    bool w_right_pending = false;
    double last_swing_peak = 0;
    std::array<double, kRecentCap> rt{}, rw{};
    long rn = 0;
    std::array<double, 3> hs_t{};
    int n_hs = 0;
    std::array<double, 3> to_t{};
    int n_to = 0;
    // Raw samples for resampling cycles.
    std::array<Raw, kRawCap> raw{};
    long raw_n = 0;
    int invalid_since_peak = 0;
  };

  void process_side(Side side, const AngleSample& s);
  void on_smoothed(Side side, double t, double h, double w);
  void emit_event(EventKind k, Side side, double t);
  void emit_cycle(Side side, double t0, double t1);

  double dt_;
  SegmenterOptions opt_;
  std::array<double, kSmoothCap> c_smooth_{}, c_slope_{};
  std::array<SideState, 2> side_{};
  std::array<GaitEventRecord, kMaxEventsPerPush> events_{};
  int n_events_ = 0;
  std::array<GaitCycle, 2> cycles_{};
  int n_cycles_ = 0;
};

struct SegmentationResult {
  std::vector<GaitEventRecord> events;
  std::vector<GaitCycle> cycles;
};
// Offline: the online segmenter run over all samples in order.
SegmentationResult segment_offline(const std::vector<AngleSample>& samples, double rate_hz,
                                   const SegmenterOptions& opt = {});

}  // namespace bws::kinematics
