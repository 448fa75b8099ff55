#include "subject/walker.hpp"

#include "core/error.hpp"
#include "core/rotation.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace bws::subject {
namespace {

constexpr double kGravity = 9.81;
constexpr double kRampStrides = 1.0;   // smooth start: amplitudes grow over one stride
constexpr double kShareRamp = 0.2;     // load hand-over, fraction of a leg's stance
constexpr double kHipPeakStep = 1e-6;  // strides, for the numerical hip velocity
// CoM construction (docs/walker.md, "CoM height"); widths are this model's choice.
constexpr double kEnvelopeWidth_m = 0.010;  // soft maximum of the two legs' bounds
constexpr double kKeepTopWidth_m = 0.008;   // soft maximum of smoothed and unsmoothed envelope
constexpr double kSmooth_s = 0.25;          // half-width of the smoothing kernel
constexpr int kSmoothNodes = 25;            // kernel nodes per side
constexpr double kHeelRockerEnd = 0.35;     // fraction of stance: heel rocker before, forefoot after
constexpr double kReachFade_m = 0.010;      // late-stance load fades over the last cm of the foot's reach

// log-sum-exp: smooth, >= max(a, b), at most width * ln 2 above it.
double soft_max(double a, double b, double width) {
  const double m = std::max(a, b);
  return m + width * std::log(std::exp((a - m) / width) + std::exp((b - m) / width));
}

void check(const char* field, double v, double lo, double hi, const char* unit) {
  if (!(v >= lo && v <= hi)) {
    std::ostringstream os;
    os << "WalkerConfig." << field << " = " << v << " is outside " << lo << " .. " << hi << " " << unit;
    throw Error(os.str());
  }
}

Eigen::Matrix3d rot(const Eigen::Vector3d& axis, double angle) {
  return Eigen::AngleAxisd(angle, axis).toRotationMatrix();
}

double clamp3(double z) { return std::clamp(z, -3.0, 3.0); }  // no wild draws from the tails

// Stance stays above 53 % so both feet are down together every step (walking,
// never a flight phase), and below 75 %.
double stance_limit(double s) { return std::clamp(s, 0.53, 0.75); }

}  // namespace

const char* event_kind_name(GaitEvent::Kind k) {
  switch (k) {
    case GaitEvent::Kind::HeelStrike: return "heel_strike";
    case GaitEvent::Kind::ToeOff: return "toe_off";
    case GaitEvent::Kind::HipPeak: return "hip_peak";
  }
  return "?";
}

void WalkerConfig::validate() const {
  validate_without_body();
  (void)BodyGeometry::from(body);  // names the bad body field
}

void WalkerConfig::validate_without_body() const {
  check("speed_mps", speed_mps, 0.4, 1.8, "m/s");
  check("variability", variability, 0.0, 3.0, "");
  check("stand_s", stand_s, 0.0, 600.0, "s");
  check("rate_hz", rate_hz, 20.0, 1000.0, "Hz");
  for (Side s : kSides) {
    for (const JointAngles* j : {&standing.offset.hip[index(s)], &standing.offset.knee[index(s)]}) {
      for (double a : {j->flexion, j->adduction, j->rotation}) {
        check("standing.offset (rad)", a, -rad(30.0), rad(30.0), "rad");
      }
    }
  }
}

VirtualWalker::VirtualWalker(const WalkerConfig& cfg, uint64_t seed)
    : cfg_(cfg),
      body_((cfg.validate(), BodyGeometry::from(cfg.body))),
      curves_(NormativeCurves::get()),
      var_rng_(Rng(seed).fork(1)),
      dt_(1.0 / cfg.rate_hz) {
  set_gait_for_speed(cfg_.speed_mps);
  phase0_ = {0.0, 0.5};

  const bool hemi = cfg_.profile == Profile::Hemiplegic;
  const bool severe = cfg_.severity == Lovett::III;
  const double k = cfg_.variability;
  if (!hemi) {
    sd_period_ = 0.025; sd_amp_ = 0.03; sd_offset_ = rad(0.8); sd_stance_ = 0.005;
  } else if (!severe) {
    sd_period_ = 0.040; sd_amp_ = 0.05; sd_offset_ = rad(1.2); sd_stance_ = 0.008;
  } else {
    sd_period_ = 0.055; sd_amp_ = 0.07; sd_offset_ = rad(1.6); sd_stance_ = 0.010;
  }
  sd_period_ *= k; sd_amp_ *= k; sd_offset_ *= k; sd_stance_ *= k;

  for (int64_t s = 0; s <= 2; ++s) draw_stride(s);
}

void VirtualWalker::set_gait_for_speed(double v) {
  // Cadence from a constant walk ratio (step length / cadence; Sekiya & Nagasaki
  // 1998): v = WR * N^2 / 60. WR scales with leg length; its value is this
  // model's choice (docs/walker.md).
  const double walk_ratio = 0.0065 * (body_.leg_length_m / 0.901);  // m / (steps/min)
  double cadence = std::sqrt(60.0 * v / walk_ratio);                  // steps/min
  const bool hemi = cfg_.profile == Profile::Hemiplegic;
  const bool severe = cfg_.severity == Lovett::III;
  if (hemi) cadence *= severe ? 0.86 : 0.93;
  stride_time_s_ = 120.0 / cadence;

  // Stance shortens and joint ranges grow with speed (trend: Kirtley; Lelas et
  // al. 2003); slopes are this model's fit.
  const double stance = kNormativeToeOff - 0.04 * (v - 1.2);
  const double hip_rom = 1.0 + 0.22 * (v - 1.2);
  const double knee_rom = 1.0 + 0.40 * (v - 1.2);
  for (Side s : kSides) {
    const int i = index(s);
    stance_[i] = stance;
    hip_rom_[i] = hip_rom;
    knee_rom_[i] = knee_rom;
    knee_delay_[i] = circumduction_[i] = hike_[i] = 0.0;
    if (!hemi) continue;
    if (s == cfg_.paretic_side) {
      stance_[i] -= severe ? 0.07 : 0.04;
      hip_rom_[i] *= severe ? 0.65 : 0.80;
      knee_rom_[i] *= severe ? 0.45 : 0.65;
      knee_delay_[i] = severe ? 0.07 : 0.04;
      circumduction_[i] = rad(severe ? 7.0 : 4.0);
      hike_[i] = rad(severe ? 5.0 : 3.0);
    } else {
      stance_[i] += severe ? 0.06 : 0.04;
    }
  }
  for (double& s : stance_) s = stance_limit(s);
}

void VirtualWalker::set_speed(double speed_mps) {
  if (!(std::isfinite(speed_mps) && speed_mps >= 0.4 && speed_mps <= 1.8))
    throw Error("walker: speed_mps must be within 0.4 .. 1.8 m/s, got " + std::to_string(speed_mps));
  cfg_.speed_mps = speed_mps;
  set_gait_for_speed(speed_mps);
}

void VirtualWalker::draw_stride(int64_t k) {
  BWS_DEMAND(k == drawn_upto_ + 1);
  StrideDraw& d = strides_[static_cast<size_t>(k & 3)];
  // Fixed draw order, so the same seed gives the same strides.
  d.period_s = stride_time_s_ * (1.0 + sd_period_ * clamp3(var_rng_.normal()));
  for (int i = 0; i < 2; ++i) {
    d.stance[i] = stance_[i];
    d.hip_rom[i] = hip_rom_[i];
    d.knee_rom[i] = knee_rom_[i];
    d.hip_scale[i] = 1.0 + sd_amp_ * clamp3(var_rng_.normal());
    d.knee_scale[i] = 1.0 + sd_amp_ * clamp3(var_rng_.normal());
    d.hip_offset[i] = sd_offset_ * clamp3(var_rng_.normal());
    d.knee_offset[i] = sd_offset_ * clamp3(var_rng_.normal());
    d.stance_delta[i] = sd_stance_ * clamp3(var_rng_.normal());
  }
  drawn_upto_ = k;
}

VirtualWalker::StrideDraw VirtualWalker::blended(double Phi) const {
  // Stride k's draw holds at the start of stride k and hands over to stride
  // k+1's with a smoothstep, so every parameter is C1 in time.
  const double kf = std::floor(std::max(Phi, 0.0));
  const auto k = static_cast<int64_t>(kf);
  const double u = smoothstep(std::max(Phi, 0.0) - kf);
  const StrideDraw& a = stride(k);
  const StrideDraw& b = stride(k + 1);
  auto mix = [u](double x, double y) { return x + u * (y - x); };
  StrideDraw d;
  d.period_s = mix(a.period_s, b.period_s);
  for (int i = 0; i < 2; ++i) {
    d.hip_scale[i] = mix(a.hip_scale[i], b.hip_scale[i]);
    d.knee_scale[i] = mix(a.knee_scale[i], b.knee_scale[i]);
    d.hip_offset[i] = mix(a.hip_offset[i], b.hip_offset[i]);
    d.knee_offset[i] = mix(a.knee_offset[i], b.knee_offset[i]);
    d.stance_delta[i] = mix(a.stance_delta[i], b.stance_delta[i]);
    d.stance[i] = mix(a.stance[i], b.stance[i]);
    d.hip_rom[i] = mix(a.hip_rom[i], b.hip_rom[i]);
    d.knee_rom[i] = mix(a.knee_rom[i], b.knee_rom[i]);
  }
  return d;
}

double VirtualWalker::period_at(double Phi) const { return blended(Phi).period_s; }

double VirtualWalker::advance(double Phi, double t0, double t1) const {
  const double walked = t1 - std::max(t0, cfg_.stand_s);
  if (walked <= 0.0) return Phi;
  return Phi + walked / period_at(Phi);
}

double VirtualWalker::leg_phase(int i, double Phi) const {
  const double raw = Phi + phase0_[static_cast<size_t>(i)];
  return raw - std::floor(raw);
}

double VirtualWalker::hip_flexion_at(Side s, double Phi) const {
  const int i = index(s);
  const double alpha = smoothstep(Phi / kRampStrides);
  const StrideDraw d = blended(Phi);
  const double psi = stance_warp(leg_phase(i, Phi), stance_limit(d.stance[i] + d.stance_delta[i]));
  const FourierCurve& H = curves_.hip_flexion;
  const double gait = rad(H.mean() + d.hip_rom[i] * d.hip_scale[i] * (H(psi) - H.mean())) + d.hip_offset[i];
  return (1.0 - alpha) * cfg_.standing.offset.hip[i].flexion + alpha * gait;
}

void VirtualWalker::evaluate_pose(double Phi, Pose& p) const {
  const NormativeCurves& c = curves_;
  const double alpha = smoothstep(Phi / kRampStrides);
  p.alpha = alpha;
  const StrideDraw d = blended(Phi);
  const bool standing = Phi <= 0.0;
  std::array<double, 2> bump{};
  for (int i = 0; i < 2; ++i) {
    const double phi = leg_phase(i, Phi);
    const double st = stance_limit(d.stance[i] + d.stance_delta[i]);
    const double psi = stance_warp(phi, st);
    p.phase[i] = standing ? 0.0 : phi;
    p.stance[i] = st;
    p.psi[i] = psi;
    bump[i] = swing_bump(psi, kNormativeToeOff);

    JointAngles hip, knee;
    hip.flexion = rad(c.hip_flexion.mean() + d.hip_rom[i] * d.hip_scale[i] * (c.hip_flexion(psi) - c.hip_flexion.mean())) +
                  d.hip_offset[i];
    const double psik = swing_delay_warp(psi, knee_delay_[i]);
    knee.flexion = rad(c.knee_flexion.min() +
                       d.knee_rom[i] * d.knee_scale[i] * (c.knee_flexion(psik) - c.knee_flexion.min())) +
                   d.knee_offset[i];
    hip.adduction = rad(c.hip_adduction(psi)) - circumduction_[i] * bump[i];
    hip.rotation = rad(c.hip_rotation(psi));
    knee.adduction = rad(c.knee_adduction(psik));
    knee.rotation = rad(c.knee_rotation(psik));
    const JointAngles& h0 = cfg_.standing.offset.hip[i];
    const JointAngles& k0 = cfg_.standing.offset.knee[i];
    auto fade = [alpha](double stand, double walk) { return (1.0 - alpha) * stand + alpha * walk; };
    p.angles.hip[i] = {fade(h0.flexion, hip.flexion), fade(h0.adduction, hip.adduction), fade(h0.rotation, hip.rotation)};
    p.angles.knee[i] = {fade(k0.flexion, knee.flexion), fade(k0.adduction, knee.adduction),
                        fade(k0.rotation, knee.rotation)};
    // Heel rise and push-off go with the leg's knee excursion: a stiff paretic
    // knee lifts the heel less, a fast walker more. Without this the trailing
    // leg's chain would disagree with the leading leg's in double support.
    const double late = smoothstep((psi - 0.30) / 0.10) * (1.0 - smoothstep((psi - 0.80) / 0.10));
    const double push = 1.0 + (d.knee_rom[i] * d.knee_scale[i] - 1.0) * late;
    p.pitch[i] = alpha * rad(c.foot_pitch(psi)) * push;
  }
  const int R = index(Side::Right), L = index(Side::Left);
  // Pelvis: list (right side up positive), yaw (right side forward positive),
  // anterior tilt; hip hiking lifts the paretic side during its swing.
  const double list = alpha * (rad(0.5 * (c.pelvis_list(p.psi[R]) - c.pelvis_list(p.psi[L]))) + hike_[R] * bump[R] -
                               hike_[L] * bump[L]);
  const double yaw = alpha * rad(0.5 * (c.pelvis_yaw(p.psi[R]) - c.pelvis_yaw(p.psi[L])));
  const double tilt = alpha * rad(0.5 * (c.pelvis_tilt(p.psi[R]) + c.pelvis_tilt(p.psi[L])));
  // Ry(+a) lowers the right side and Rx(+a) lifts the forward axis (posterior tilt).
  const Eigen::Matrix3d R_wp = rot(Eigen::Vector3d::UnitZ(), yaw) * rot(Eigen::Vector3d::UnitY(), -list) *
                               rot(Eigen::Vector3d::UnitX(), -tilt);
  p.q_wb[index(Segment::Pelvis)] = Eigen::Quaterniond(R_wp);

  double wsum = 0.0;
  std::array<double, 2> w{}, hf{};
  for (int i = 0; i < 2; ++i) {
    const auto side = static_cast<Side>(i);
    const Eigen::Matrix3d R_wt = R_wp * joint_rotation(Joint::Hip, side, p.angles.hip[i]);
    const Eigen::Matrix3d R_ws = R_wt * joint_rotation(Joint::Knee, side, p.angles.knee[i]);
    p.q_wb[index(thigh(side))] = Eigen::Quaterniond(R_wt);
    p.q_wb[index(shank(side))] = Eigen::Quaterniond(R_ws);
    // Leg chain with the foot flat, belt -> ankle -> knee -> hip -> mid-hip
    // (segment z axes point proximal). No pitched foot puts the ankle lower.
    const double lateral = (side == Side::Right ? 0.5 : -0.5) * body_.hip_width_m;
    p.flat_h[i] = body_.ankle_height_m + body_.shank_m * R_ws(2, 2) + body_.thigh_m * R_wt(2, 2) - lateral * R_wp(2, 0);
    const double phi = leg_phase(i, Phi);
    p.contact[i] = standing || phi < p.stance[i];
    // The foot-flat chain bounds the hip from below for either leg: a stance
    // foot cannot sink, a swing foot's sole must stay above the belt.
    p.bound_h[i] = p.flat_h[i];
    if (p.contact[i]) {
      const double u = standing ? 0.5 : phi / p.stance[i];
      const double bell = smoothstep(u / kShareRamp) * smoothstep((1.0 - u) / kShareRamp);
      // Start-up stride: from an even stance share to the gait's hand-over.
      w[i] = (1.0 - alpha) * 0.5 + alpha * bell;
      hf[i] = (1.0 - alpha) * 0.5 + alpha * (1.0 - smoothstep((u - 0.2) / 0.5));
    }
    wsum += w[i];
  }
  BWS_DEMAND(wsum > 0.0);  // stance > 50 % on both legs: one foot is always down
  for (int i = 0; i < 2; ++i) {
    p.share[i] = w[i];  // normalised in evaluate(), after the reach check
    p.heel_frac[i] = hf[i];
  }
  // Soft maximum of the two bounds; the (1 - alpha) term makes it exact while
  // standing (both bounds equal the leg length there).
  p.envelope = soft_max(p.bound_h[0], p.bound_h[1], kEnvelopeWidth_m) - (1.0 - alpha) * kEnvelopeWidth_m * std::log(2.0);
}

void VirtualWalker::evaluate(double Phi, Pose& p) const {
  evaluate_pose(Phi, p);
  // The hip does not follow the kinks of the bounds' envelope: it takes the
  // envelope smoothed over +-kSmooth_s (raised-cosine kernel in time), kept
  // above the unsmoothed envelope by a second soft maximum, so it never dips
  // below a bound (swing foot above the belt) and keeps the inverted-pendulum
  // tops. A pure function of Phi, so deterministic and allocation-free.
  const double stride_s = period_at(Phi);
  double sum = 0.0, wtot = 0.0;
  Pose q;
  for (int k = -kSmoothNodes; k <= kSmoothNodes; ++k) {
    const double wk = 0.5 + 0.5 * std::cos(kPi * k / (kSmoothNodes + 1.0));
    const double Phi_k = Phi + (kSmooth_s * k / kSmoothNodes) / stride_s;
    evaluate_pose(Phi_k, q);
    sum += wk * q.envelope;
    wtot += wk;
  }
  const double smooth = soft_max(sum / wtot, p.envelope, kKeepTopWidth_m);
  const double target = p.envelope + p.alpha * (smooth - p.envelope);
  // Each stance foot pitches so that its chain meets the target: heel rocker in
  // the first part of stance, forefoot / toe rocker after; where it cannot
  // reach, its chain stays short and the load-share blend covers the gap.
  // Where the late-stance foot cannot reach the hip even on its toe tip, it
  // leaves the belt (geometric toe-off, at or before the scheduled one); its
  // load share fades out over the last kReachFade_m of reach, so the share is
  // exactly zero when contact ends.
  const double ankle_max = ankle_height_above_belt(body_, body_.highest_pitch_rad);
  double wsum = 0.0;
  for (int i = 0; i < 2; ++i) {
    const double leg_above_ankle = p.flat_h[i] - body_.ankle_height_m;
    if (p.contact[i]) {
      const double u = p.phase[i] / p.stance[i];
      const double need = target - leg_above_ankle;
      // Early stance rocks on the heel; a hip higher than the heel can lift it
      // (vaulting over a stiff swing leg) and late stance rise onto the forefoot.
      bool heel_reaches = true;
      const double heel_pitch = heel_pitch_for_ankle_height(body_, need, &heel_reaches);
      const bool on_heel = u < kHeelRockerEnd && (heel_reaches || heel_pitch == 0.0);
      p.pitch[i] = on_heel ? heel_pitch : forefoot_pitch_for_ankle_height(body_, need);
      if (p.alpha > 0.0 && u > 0.5) {
        p.share[i] *= smoothstep((ankle_max - need) / kReachFade_m);
        if (need >= ankle_max) p.contact[i] = false;
      }
    }
    if (!p.contact[i] && ankle_height_above_belt(body_, p.pitch[i]) > target - leg_above_ankle) {
      // A swing foot whose pitch curve would dip its heel or toe into the belt
      // turns just enough to clear it (dorsiflexes against toe drag).
      const double room = target - leg_above_ankle;
      p.pitch[i] = p.pitch[i] > 0.0 ? heel_pitch_for_ankle_height(body_, room) : forefoot_pitch_for_ankle_height(body_, room);
    }
    p.chain_h[i] = leg_above_ankle + ankle_height_above_belt(body_, p.pitch[i]);
    wsum += p.share[i];
  }
  BWS_DEMAND(wsum > 0.0);
  p.com_h = 0.0;
  for (int i = 0; i < 2; ++i) {
    p.share[i] /= wsum;
    p.com_h += p.share[i] * p.chain_h[i];
  }
  for (int i = 0; i < 2; ++i) p.clearance[i] = p.contact[i] ? 0.0 : p.com_h - p.chain_h[i];
}

void VirtualWalker::push_event(GaitEvent::Kind k, Side s, double t) {
  BWS_DEMAND(out_.n_events < static_cast<int>(out_.events.size()));
  out_.events[static_cast<size_t>(out_.n_events++)] = GaitEvent{k, s, t, -1};
}

void VirtualWalker::find_events(double Phi0, double Phi1, double t0, const std::array<bool, 2>& c0,
                                const std::array<bool, 2>& c1) {
  out_.n_events = 0;
  if (!(Phi1 > Phi0)) return;
  // Within one sample the gait position moves linearly in time (that is how it is integrated).
  auto time_at = [&](double Phi) { return t0 + dt_ * (Phi - Phi0) / (Phi1 - Phi0); };
  auto bisect = [&](auto&& f) {  // f(Phi0) < 0 <= f(Phi1)
    double a = Phi0, b = Phi1;
    for (int it = 0; it < 60; ++it) {
      const double m = 0.5 * (a + b);
      (f(m) < 0.0 ? a : b) = m;
    }
    return 0.5 * (a + b);
  };
  for (int i = 0; i < 2; ++i) {
    const auto side = static_cast<Side>(i);
    const double raw0 = Phi0 + phase0_[i], raw1 = Phi1 + phase0_[i];
    const double m0 = std::floor(raw0);
    if (std::floor(raw1) > m0) push_event(GaitEvent::Kind::HeelStrike, side, time_at(m0 + 1.0 - phase0_[i]));
    // Toe-off: contact ends (scheduled stance end, or earlier where the foot
    // can no longer reach the hip); bisection on the contact flag itself.
    if (c0[i] && !c1[i]) {
      Pose q;
      auto off = [&](double Phi) { evaluate(Phi, q); return q.contact[i] ? -1.0 : 1.0; };
      push_event(GaitEvent::Kind::ToeOff, side, time_at(bisect(off)));
    }
    // Hip-flexion peak: velocity crosses from + to - inside the late-swing window.
    auto neg_vel = [&](double Phi) {
      return -(hip_flexion_at(side, Phi + kHipPeakStep) - hip_flexion_at(side, Phi - kHipPeakStep));
    };
    const double phi1 = leg_phase(i, Phi1);
    const bool window = phi1 > 0.65 || phi1 < 0.25;
    if (window && neg_vel(Phi0) < 0.0 && neg_vel(Phi1) >= 0.0) {
      push_event(GaitEvent::Kind::HipPeak, side, time_at(bisect(neg_vel)));
    }
  }
  // Time order, then number cycles: the hip peak opens the side's next cycle.
  std::sort(out_.events.begin(), out_.events.begin() + out_.n_events,
            [](const GaitEvent& a, const GaitEvent& b) { return a.t_s < b.t_s; });
  for (int e = 0; e < out_.n_events; ++e) {
    GaitEvent& ev = out_.events[static_cast<size_t>(e)];
    if (ev.kind == GaitEvent::Kind::HipPeak) ++cycle_[index(ev.side)];
    ev.cycle = cycle_[index(ev.side)];
  }
}

const WalkerSample& VirtualWalker::step() {
  auto ensure_drawn = [this](double Phi) {
    while (drawn_upto_ < static_cast<int64_t>(std::floor(Phi)) + 2) draw_stride(drawn_upto_ + 1);
  };
  if (n_ == 0) {
    Phi_prev_ = Phi_now_ = 0.0;
    evaluate(0.0, now_);
    prev_ = now_;
    Phi_next_ = advance(0.0, 0.0, dt_);
    ensure_drawn(Phi_next_);
    evaluate(Phi_next_, next_);
  }
  const double t = static_cast<double>(n_) * dt_;
  find_events(Phi_prev_, Phi_now_, t - dt_, prev_.contact, now_.contact);

  out_.t_s = t;
  out_.q_wb = now_.q_wb;
  out_.angles = now_.angles;
  out_.com_height_m = now_.com_h;
  // Vertical load = m (g + CoM acceleration), from the CoM trajectory itself.
  const double acc = (next_.com_h - 2.0 * now_.com_h + prev_.com_h) / (dt_ * dt_);
  // A foot can push but not pull: where the blended chain accelerates the CoM
  // down faster than gravity the load is clamped at zero.
  const double load = std::max(0.0, body_.mass_kg * (kGravity + acc));
  for (int i = 0; i < 2; ++i) {
    out_.contact[i] = now_.contact[i];
    out_.load_share[i] = now_.share[i];
    out_.heel_load_n[i] = load * now_.share[i] * now_.heel_frac[i];
    out_.forefoot_load_n[i] = load * now_.share[i] * (1.0 - now_.heel_frac[i]);
    out_.phase[i] = now_.phase[i];
    out_.foot_pitch_rad[i] = now_.pitch[i];
    out_.leg_height_m[i] = now_.chain_h[i];
    out_.clearance_m[i] = now_.clearance[i];
    out_.cycle[i] = cycle_[i];
  }
  out_.walking = Phi_now_ > 0.0;

  // Shift the three-sample window one step ahead.
  ++n_;
  prev_ = now_;
  now_ = next_;
  Phi_prev_ = Phi_now_;
  Phi_now_ = Phi_next_;
  Phi_next_ = advance(Phi_now_, static_cast<double>(n_) * dt_, static_cast<double>(n_ + 1) * dt_);
  ensure_drawn(Phi_next_);
  evaluate(Phi_next_, next_);
  return out_;
}

}  // namespace bws::subject
