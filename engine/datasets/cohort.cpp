#include "datasets/cohort.hpp"

#include "core/error.hpp"
#include "core/rotation.hpp"
#include "core/version.hpp"
#include "datasets/pairing.hpp"
#include "kinematics/angles.hpp"
#include "kinematics/calibration.hpp"
#include "kinematics/segmentation.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <mutex>
#include <thread>

namespace bws::datasets {
namespace {

using estimation::CyclePair;
using estimation::SubjectProfile;
using nlohmann::json;

double draw(Rng& r, const NormalDist& d) {
  for (int i = 0; i < 100; ++i) {
    const double x = r.normal(d.mean, d.sd);
    if (x >= d.lo && x <= d.hi) return x;
  }
  return std::clamp(d.mean, d.lo, d.hi);
}

// Fixed stream labels, so adding a draw to one part never shifts another.
constexpr uint64_t kSubjectStream = 0x5u;
constexpr uint64_t kWalkStream = 0x77u;

json dist_json(const NormalDist& d) { return {{"mean", d.mean}, {"sd", d.sd}, {"lo", d.lo}, {"hi", d.hi}}; }

json options_json(const CohortOptions& o) {
  return {{"healthy", o.healthy},
          {"lovett_iii", o.lovett_iii},
          {"lovett_iv", o.lovett_iv},
          {"first_subject_id", o.first_subject_id},
          {"speeds_mps", o.speeds},
          {"cycles_per_speed", o.cycles_per_speed},
          {"height_male_m", dist_json(o.height_male_m)},
          {"height_female_m", dist_json(o.height_female_m)},
          {"leg_ratio", dist_json(o.leg_ratio)},
          {"bmi", dist_json(o.bmi)},
          {"variability", o.variability},
          {"standing_flexion_sd_deg", o.standing_flexion_sd_deg},
          {"stand_s", o.stand_s},
          {"skip_walking_s", o.skip_walking_s},
          {"imu_errors", o.imu.to_json()},
          {"angles", o.true_angles ? "walker truth" : "IMU pipeline (static calibration, heading from walking)"},
          {"seed", o.seed}};
}

json subject_json(const CohortSubject& s) {
  return {{"id", s.id},
          {"profile", estimation::profile_name(s.profile)},
          {"sex", s.male ? "m" : "f"},
          {"height_m", s.body.height_m},
          {"leg_ratio", s.body.leg_ratio},
          {"mass_kg", s.body.mass_kg},
          {"paretic_side", s.profile == SubjectProfile::Healthy ? "none" : side_code(s.paretic_side)},
          {"source_side", side_code(s.source_side)},
          {"standing_hip_flexion_deg", s.standing_hip_flexion_deg},
          {"standing_knee_flexion_deg", s.standing_knee_flexion_deg}};
}

// One walk at one speed: true CoM series plus the detected cycles.
struct Walk {
  Series com;
  std::vector<kinematics::GaitCycle> cycles;
};

Walk walk(const CohortOptions& opt, const subject::WalkerConfig& cfg, uint64_t walker_seed, uint64_t imu_seed,
          double walk_s) {
  subject::VirtualWalker w(cfg, walker_seed);
  subject::ImuSimulator imu(MountingConfig::paper_default(), opt.imu, imu_seed);
  const size_t n = static_cast<size_t>(std::lround((cfg.stand_s + walk_s) * cfg.rate_hz));
  Walk out;
  out.com.source = "walker CoM truth";
  out.com.t.reserve(n);
  out.com.v.reserve(n);
  std::vector<ImuFrame> frames;
  std::vector<kinematics::AngleSample> angles(n);
  if (!opt.true_angles) frames.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    const subject::WalkerSample& s = w.step();
    out.com.t.push_back(s.t_s);
    out.com.v.push_back(s.com_height_m);
    if (opt.true_angles) {
      angles[i] = truth_sample(s);
    } else {
      frames.push_back(imu.measure(s).frame);
    }
  }
  if (!opt.true_angles) {
    // As the kinematics pipeline runs on a recording: static calibration over
    // the standing window (trimmed 0.5 s at the start, 0.2 s before walking),
    // heading from the walking direction.
    const kinematics::TimeWindow stand{0.5, cfg.stand_s - 0.2};
    const kinematics::TimeWindow walking{cfg.stand_s + opt.skip_walking_s, cfg.stand_s + walk_s};
    const double heading = kinematics::heading_from_walking(frames, stand, walking);
    const kinematics::Calibration cal =
        kinematics::calibrate_static(frames, stand, MountingConfig::paper_default(), {}, heading, "virtual walker");
    const kinematics::JointAngleEstimator est(cal.q_sb);
    for (size_t i = 0; i < n; ++i) est.compute(frames[i], angles[i]);
  }
  out.cycles = kinematics::segment_offline(angles, cfg.rate_hz).cycles;
  return out;
}

}  // namespace

void CohortOptions::validate() const {
  auto need = [](bool ok, const std::string& what) {
    if (!ok) throw Error("cohort options: " + what);
  };
  need(healthy >= 0 && lovett_iii >= 0 && lovett_iv >= 0, "subject counts must not be negative");
  need(healthy + lovett_iii + lovett_iv > 0, "no subjects (healthy + lovett_iii + lovett_iv = 0)");
  need(!speeds.empty(), "no speeds");
  for (double v : speeds)
    need(v >= 0.4 && v <= 1.8, "speed " + std::to_string(v) + " m/s is outside the walker's 0.4 .. 1.8 m/s");
  need(cycles_per_speed >= 1, "cycles_per_speed = " + std::to_string(cycles_per_speed) + " must be at least 1");
  need(stand_s >= 2.0, "stand_s = " + std::to_string(stand_s) + " s: the calibration needs at least 2 s standing");
  need(skip_walking_s >= 0, "skip_walking_s must not be negative");
  need(standing_flexion_sd_deg >= 0 && standing_flexion_sd_deg <= 10,
       "standing_flexion_sd_deg = " + std::to_string(standing_flexion_sd_deg) + " is outside 0 .. 10");
  need(threads >= 1 && threads <= 64, "threads = " + std::to_string(threads) + " is outside 1 .. 64");
  imu.validate();
}

std::vector<CohortSubject> draw_subjects(const CohortOptions& opt) {
  opt.validate();
  std::vector<CohortSubject> out;
  const int n = opt.healthy + opt.lovett_iii + opt.lovett_iv;
  for (int i = 0; i < n; ++i) {
    CohortSubject s;
    s.id = opt.first_subject_id + i;
    s.profile = i < opt.healthy                      ? SubjectProfile::Healthy
                : i < opt.healthy + opt.lovett_iii ? SubjectProfile::HemiplegicIII
                                                   : SubjectProfile::HemiplegicIV;
    // Keyed by id, so subject 7 is the same person in every cohort with this seed.
    Rng r = Rng(opt.seed).fork(kSubjectStream).fork(static_cast<uint64_t>(s.id));
    s.male = r.uniform() < 0.5;
    s.body.height_m = draw(r, s.male ? opt.height_male_m : opt.height_female_m);
    s.body.leg_ratio = draw(r, opt.leg_ratio);
    s.body.mass_kg = draw(r, opt.bmi) * s.body.height_m * s.body.height_m;
    const bool right = r.uniform() < 0.5;
    s.paretic_side = right ? Side::Right : Side::Left;
    // Healthy: the "paretic" draw picks the source side's opposite, i.e. a
    // random side per subject; hemiplegic: the non-paretic side.
    s.source_side = right ? Side::Left : Side::Right;
    s.standing_hip_flexion_deg = r.normal(0.0, opt.standing_flexion_sd_deg);
    s.standing_knee_flexion_deg = r.normal(0.0, opt.standing_flexion_sd_deg);
    out.push_back(s);
  }
  return out;
}

std::vector<CyclePair> make_unit(const CohortOptions& opt, const CohortSubject& s, size_t speed_index) {
  BWS_DEMAND(speed_index < opt.speeds.size());
  subject::WalkerConfig cfg;
  cfg.speed_mps = opt.speeds[speed_index];
  cfg.profile = s.profile == SubjectProfile::Healthy ? subject::Profile::Healthy : subject::Profile::Hemiplegic;
  cfg.severity = s.profile == SubjectProfile::HemiplegicIII ? subject::Lovett::III : subject::Lovett::IV;
  cfg.paretic_side = s.paretic_side;
  cfg.body = s.body;
  cfg.variability = opt.variability;
  cfg.stand_s = opt.stand_s;
  for (Side side : kSides) {
    cfg.standing.offset.hip[index(side)].flexion = rad(std::clamp(s.standing_hip_flexion_deg, -25.0, 25.0));
    cfg.standing.offset.knee[index(side)].flexion = rad(std::clamp(s.standing_knee_flexion_deg, -25.0, 25.0));
  }
  Rng r = Rng(opt.seed).fork(kWalkStream).fork(static_cast<uint64_t>(s.id)).fork(speed_index);
  const uint64_t walker_seed = r.next_u64(), imu_seed = r.next_u64();
  const double stride = subject::VirtualWalker(cfg, walker_seed).nominal_stride_time_s();

  PairContext ctx;
  ctx.subject = s.id;
  ctx.profile = s.profile;
  ctx.side = s.source_side;
  ctx.height_m = s.body.height_m;
  ctx.leg_ratio = s.body.leg_ratio;
  ctx.min_start_s = opt.stand_s + opt.skip_walking_s;
  ctx.speed_mps = [v = cfg.speed_mps](double, double) { return v; };
  const size_t want = static_cast<size_t>(opt.cycles_per_speed);
  // Enough walking for the wanted pairs plus margin for missed cycles; if the
  // segmenter still found too few adjacent pairs, walk again, longer (same
  // seeds, so the result stays deterministic).
  double walk_s = opt.skip_walking_s + (static_cast<double>(want) + 4.0) * stride * 1.15 + 2.0;
  for (int attempt = 0; attempt < 4; ++attempt, walk_s *= 1.6) {
    const Walk w = walk(opt, cfg, walker_seed, imu_seed, walk_s);
    std::vector<CyclePair> pairs = pair_cycles(w.cycles, w.com, ctx, want);
    if (pairs.size() == want) return pairs;
  }
  throw Error("cohort: subject " + std::to_string(s.id) + " at " + std::to_string(cfg.speed_mps) +
              " m/s: fewer than " + std::to_string(want) + " adjacent cycle pairs detected after " +
              std::to_string(walk_s / 1.6) + " s of walking");
}

estimation::Dataset make_cohort(const CohortOptions& opt, const CohortProgress& progress) {
  const std::vector<CohortSubject> subjects = draw_subjects(opt);
  const size_t n_speeds = opt.speeds.size();
  const size_t n_units = subjects.size() * n_speeds;
  std::vector<std::vector<CyclePair>> results(n_units);
  std::vector<std::exception_ptr> errors(n_units);
  std::atomic<size_t> next{0};
  std::mutex progress_mutex;
  int done = 0;
  auto worker = [&]() {
    for (size_t u = next++; u < n_units; u = next++) {
      try {
        results[u] = make_unit(opt, subjects[u / n_speeds], u % n_speeds);
      } catch (...) {
        errors[u] = std::current_exception();
      }
      std::lock_guard<std::mutex> lock(progress_mutex);
      ++done;
      if (progress) progress(done, static_cast<int>(n_units));
    }
  };
  const int n_threads = static_cast<int>(std::min<size_t>(static_cast<size_t>(opt.threads), n_units));
  std::vector<std::thread> pool;
  for (int i = 1; i < n_threads; ++i) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);

  estimation::Dataset d;
  json subjects_json = json::array();
  for (const CohortSubject& s : subjects) subjects_json.push_back(subject_json(s));
  d.header_json = json{{"generator", "bws cohort (virtual walker)"},
                       {"software", {{"version", kVersion}}},
                       {"options", options_json(opt)},
                       {"subjects", subjects_json}}
                      .dump();
  // Fixed merge order: subject-major, then speed in the order given.
  for (auto& r : results) d.pairs.insert(d.pairs.end(), r.begin(), r.end());
  return d;
}

}  // namespace bws::datasets
