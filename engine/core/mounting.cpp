#include "core/mounting.hpp"

#include "core/error.hpp"

#include <cmath>
#include <sstream>

namespace bws {
namespace {

Eigen::Vector3d parse_axis(const std::string& token, const std::string& whole) {
  if (token.size() != 2 || (token[0] != '+' && token[0] != '-')) {
    throw Error("mounting '" + whole + "': '" + token + "' is not a signed axis like +x or -z");
  }
  const double sign = token[0] == '+' ? 1.0 : -1.0;
  switch (token[1]) {
    case 'x': case 'X': return sign * Eigen::Vector3d::UnitX();
    case 'y': case 'Y': return sign * Eigen::Vector3d::UnitY();
    case 'z': case 'Z': return sign * Eigen::Vector3d::UnitZ();
    default: break;
  }
  throw Error("mounting '" + whole + "': axis '" + token + "' is not x, y or z");
}

}  // namespace

SensorMounting parse_mounting(const std::string& axes) {
  std::array<Eigen::Vector3d, 3> cols;
  std::stringstream ss(axes);
  std::string token;
  int n = 0;
  while (std::getline(ss, token, ',')) {
    if (n == 3) throw Error("mounting '" + axes + "': more than three axes");
    cols[n++] = parse_axis(token, axes);
  }
  if (n != 3) throw Error("mounting '" + axes + "': expected three axes such as +z,-y,+x");
  // Column i of R_BS is the segment-frame direction of sensor axis i.
  Eigen::Matrix3d R_bs;
  R_bs << cols[0], cols[1], cols[2];
  const double det = R_bs.determinant();
  if (std::abs(det) < 0.5) throw Error("mounting '" + axes + "': axes repeat");
  if (det < 0) throw Error("mounting '" + axes + "': axes form a left-handed frame");
  SensorMounting m;
  m.q_sb = Eigen::Quaterniond(R_bs.transpose());
  return m;
}

std::string format_mounting(const SensorMounting& m) {
  const Eigen::Matrix3d R_bs = m.q_sb.toRotationMatrix().transpose();
  std::string out;
  for (int c = 0; c < 3; ++c) {
    int best = 0;
    for (int r = 1; r < 3; ++r)
      if (std::abs(R_bs(r, c)) > std::abs(R_bs(best, c))) best = r;
    if (c) out += ',';
    out += R_bs(best, c) >= 0 ? '+' : '-';
    out += static_cast<char>('x' + best);
  }
  return out;
}

MountingConfig MountingConfig::paper_default() {
  MountingConfig c;
  c.sensor[index(Segment::Pelvis)] = parse_mounting("+x,+z,-y");
  c.sensor[index(Segment::ThighR)] = parse_mounting("+z,-y,+x");
  c.sensor[index(Segment::ShankR)] = parse_mounting("+z,-y,+x");
  c.sensor[index(Segment::ThighL)] = parse_mounting("+z,+y,-x");
  c.sensor[index(Segment::ShankL)] = parse_mounting("+z,+y,-x");
  return c;
}

}  // namespace bws
