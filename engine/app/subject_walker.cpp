#include "app/subject_walker.hpp"

#include "core/error.hpp"

namespace bws::app {

subject::WalkerConfig walker_for(const SubjectFile& s, WalkerUse use) {
  subject::WalkerConfig w;
  w.body.height_m = s.height_m;
  w.body.leg_ratio = s.leg_length_m / s.height_m;
  w.body.mass_kg = s.mass_kg;
  if (use == WalkerUse::Simulated) {
    try {
      (void)subject::BodyGeometry::from(w.body);
    } catch (const Error& e) {
      throw Error(s.source + ": the virtual walker cannot stand in for this body: " + e.what() +
                  " (a live session, --hw, takes it)");
    }
  }
  w.stand_s = 3.0;  // the paper's standing calibration
  w.speed_mps = 0.8;  // the walker's first strides; the protocol sets the belt
  if (!s.paretic_side) {
    w.profile = subject::Profile::Healthy;
    return w;
  }
  w.profile = subject::Profile::Hemiplegic;
  w.paretic_side = *s.paretic_side;
  if (use == WalkerUse::SessionOnly) {
    w.severity = s.lovett <= 3 ? subject::Lovett::III : subject::Lovett::IV;  // not used by a live session
    return w;
  }
  if (s.lovett == 3) w.severity = subject::Lovett::III;
  else if (s.lovett == 4) w.severity = subject::Lovett::IV;
  else
    throw Error(s.source + ": lovett " + lovett_roman(s.lovett) +
                ": the virtual walker models Lovett III and IV paretic legs only");
  return w;
}

}  // namespace bws::app
