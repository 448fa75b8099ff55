#include "core/types.hpp"

namespace bws {

const char* segment_name(Segment s) {
  switch (s) {
    case Segment::Pelvis: return "pelvis";
    case Segment::ThighR: return "thigh_r";
    case Segment::ShankR: return "shank_r";
    case Segment::ThighL: return "thigh_l";
    case Segment::ShankL: return "shank_l";
  }
  return "?";
}

}  // namespace bws
