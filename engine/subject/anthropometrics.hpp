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
  double hip_width_m;      // distance between the hip joint centres
  double mass_kg;

  // Throws bws::Error naming the field if a value is outside the ranges the
  // proportions were made for.
  static BodyGeometry from(const Anthropometrics& a);
};

// Height of the ankle joint centre above the belt for a foot pitched by `pitch`
// (rad, toe up positive) that rests on whichever of heel or forefoot is lower:
// the heel rocker for pitch > 0, the forefoot rocker for pitch < 0. The two are
// joined by a smooth maximum (width 1 mm) so the CoM height stays smooth.
double ankle_height_above_belt(const BodyGeometry& g, double pitch_rad);

}  // namespace bws::subject
