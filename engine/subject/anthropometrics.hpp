#pragma once
// Body dimensions of the virtual subject, from body height and the
// leg-length/height ratio. Segment proportions follow Drillis & Contini as
// tabulated by Winter (thigh 0.245 H, shank 0.246 H, ankle height 0.039 H,
// foot length 0.152 H); their sum 0.530 H is the standing hip height, so the
// three vertical segments are scaled together to make
//   thigh + shank + ankle height = leg_ratio * height   exactly.

namespace bws::subject {

struct Anthropometrics {
  double height_m = 1.70;
  double leg_ratio = 0.53;  // leg length (standing hip-joint-centre height above the belt) / height
  double mass_kg = 70.0;
};

struct BodyGeometry {
  double leg_length_m;     // thigh + shank + ankle height
  double thigh_m;          // hip joint centre -> knee joint centre
  double shank_m;          // knee joint centre -> ankle joint centre
  double ankle_height_m;   // ankle joint centre above the sole, foot flat
  double heel_m;           // ankle -> heel contact point, along the foot
  double forefoot_m;       // ankle -> metatarsal heads (forefoot rocker), along the foot
  double toe_m;            // metatarsal heads -> toe tip (toe rocker)
  double toe_break_rad;    // toe (MTP) dorsiflexion at which the toes stop lying flat
  double highest_pitch_rad;  // foot pitch (< 0) at which the ankle is highest (on the toe tip)
  double hip_width_m;      // distance between the hip joint centres
  double mass_kg;

  // Throws bws::Error naming the field if a value is outside the ranges the
  // proportions were made for.
  static BodyGeometry from(const Anthropometrics& a);
};

// Height of the ankle joint centre above the belt for a foot pitched by `pitch`
// (rad, toe up positive) that rests on whichever point is lowest: the heel
// rocker for pitch > 0; for pitch < 0 the forefoot rocker (metatarsal heads,
// toes flat on the belt) and, once the toe joint is dorsiflexed beyond
// toe_break_rad, the toe tip (toe rocker):
//   heel = h cos p + d_heel sin p,  fore = h cos p - d_fore sin p,
//   toe  = fore + l_toe sin(-p - toe_break)
// joined by smooth maxima (width e = 1 mm) so the CoM height stays smooth:
//   smax(a, b) = (a + b)/2 + sqrt(((a - b)/2)^2 + e^2) - e,  hf = smax(heel, fore),
//   ankle = e ln(exp(hf/e) + exp(toe/e))   (exactly hf while the toe tip is clear of the belt).
double ankle_height_above_belt(const BodyGeometry& g, double pitch_rad);

// Inverse of ankle_height_above_belt for a raised heel: the foot pitch (rad, <= 0)
// that puts the ankle joint centre `ankle_height` above the belt. On
// [highest_pitch_rad, 0] the height rises monotonically from the foot-flat
// ankle height to its highest, so the root is unique; bisection to 1e-15 rad.
// Heights outside that range give the nearest end (0 or the highest pitch) and
// *reachable = false.
double forefoot_pitch_for_ankle_height(const BodyGeometry& g, double ankle_height, bool* reachable = nullptr);

// The same for the heel rocker (loading response): the pitch (rad, >= 0, toe up)
// on [0, atan(heel_m / ankle_height_m)] -- where the ankle over the heel is
// highest -- that puts the ankle `ankle_height` above the belt; nearest end and
// *reachable = false outside that range.
double heel_pitch_for_ankle_height(const BodyGeometry& g, double ankle_height, bool* reachable = nullptr);

}  // namespace bws::subject
