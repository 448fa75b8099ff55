#pragma once
// A gaittoolbox trial folder written from the virtual walker, laid out as the
// gaittoolbox keeps its Vicon data (vicon/<trial>.csv, `//` header lines,
// metres, 100 Hz): segment quaternions qRPV/qRTH/qRSK/qLTH/qLSK (scalar first,
// Vicon segment frames: q_vicon = q_bws * Rz(+90 deg), the inverse of
// read_gaittoolbox_vicon's turn), PELV_1..3 (the pelvis point 0.094 m above
// the hip joint centres, as S02's is, walking forward along y at the belt
// speed, as overground) and the hip joint centres' heights LFEP_3/RFEP_3 (the
// walker's mid-hip height for both: its pelvis has no obliquity; a swing leg's
// chain height is not where its hip joint centre is). Shared by the datasets
// unit test and the CLI test.

#include "core/rotation.hpp"
#include "subject/walker.hpp"

#include <Eigen/Geometry>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

namespace bws::test {

inline constexpr double kPelvAboveHjcM = 0.094;

inline void write_gaittoolbox_walk(const std::string& dir, const std::string& trial, const subject::WalkerConfig& cfg,
                                   uint64_t seed, int samples) {
  std::filesystem::create_directories(dir + "/vicon");
  std::ofstream f(dir + "/vicon/" + trial + ".csv");
  f << "// fs=100 nSamples=" << samples << "\n// posUnit=m\n";
  f << "PELV_1,PELV_2,PELV_3,LFEP_3,RFEP_3";
  const char* names[kNumSegments] = {"qRPV", "qRTH", "qRSK", "qLTH", "qLSK"};  // Segment order
  for (const char* n : names) f << "," << n << "_1," << n << "_2," << n << "_3," << n << "_4";
  f << "\n";
  subject::VirtualWalker w(cfg, seed);
  const Eigen::Quaterniond to_vicon(Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitZ()));
  char cell[96];
  for (int i = 0; i < samples; ++i) {
    const subject::WalkerSample& s = w.step();
    std::snprintf(cell, sizeof cell, "0,%.6f,%.6f,%.6f,%.6f", cfg.speed_mps * s.t_s, s.com_height_m + kPelvAboveHjcM,
                  s.com_height_m, s.com_height_m);
    f << cell;
    for (int k = 0; k < kNumSegments; ++k) {
      const Eigen::Quaterniond q = s.q_wb[k] * to_vicon;
      std::snprintf(cell, sizeof cell, ",%.9f,%.9f,%.9f,%.9f", q.w(), q.x(), q.y(), q.z());
      f << cell;
    }
    f << "\n";
  }
}

}  // namespace bws::test
