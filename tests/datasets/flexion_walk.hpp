#pragma once
// The walk the angle-file tests write in each form (CSV, OpenSim, C3D, Vicon
// Nexus export) and read back: hip and knee flexion at sample i of 100 Hz,
// degrees, one stride of 1.1 s; and how the pairs of a walk read from one
// form are held against those of its CSV form.
#include "core/rotation.hpp"
#include "datasets/recorded.hpp"
#include "estimation/dataset.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <utility>
#include <vector>

namespace bws::datasets::test {

inline double hip_at(double i) { return 10.0 + 20.0 * std::sin(2 * kPi * i * 0.01 / 1.1); }
inline double knee_at(double i) { return 32.0 + 30.0 * std::sin(2 * kPi * i * 0.01 / 1.1 - 1.0); }

// As many pairs as the CSV form gives (at least 12), each point of each
// next cycle's CoM height within tolerance.
inline void expect_same_pairs(const estimation::Dataset& got, const estimation::Dataset& csv, double tolerance) {
  ASSERT_GE(got.pairs.size(), 12u);
  ASSERT_EQ(got.pairs.size(), csv.pairs.size());
  for (size_t i = 0; i < got.pairs.size(); ++i)
    for (size_t k = 0; k < got.pairs[i].com_next.size(); ++k)
      ASSERT_NEAR(got.pairs[i].com_next[k], csv.pairs[i].com_next[k], tolerance) << "pair " << i << " point " << k;
}

// A walk's file that holds the hip joint centres and the pelvis markers
// around its CSV form's reference height (`points`): with each as the
// reference point it gives the CSV form's pairs, and the note names the
// points averaged (`subject` their prefix, e.g. "Sub:"; `frames_note` the
// rest, e.g. "2000 of 2000 frames seen").
inline void expect_reference_points_give_the_csv_pairs(const std::string& angles, const std::string& points,
                                                       const RecordedSubject& subj, const estimation::Dataset& csv,
                                                       double tolerance, const std::string& subject,
                                                       const std::string& frames_note) {
  const std::string p = subject;
  for (const auto& [point, averaged] :
       {std::pair{ReferencePoint::HipJointCentres, p + "LHJC Z, " + p + "RHJC Z"},
        std::pair{ReferencePoint::PelvisMarkers, p + "LASI Z, " + p + "RASI Z, " + p + "LPSI Z, " + p + "RPSI Z"}}) {
    RecordedSubject at = subj;
    at.reference_point = point;
    std::vector<std::string> notes;
    expect_same_pairs(dataset_from_kinematics_csv(angles, points, at, &notes), csv, tolerance);
    ASSERT_EQ(notes.size(), 1u);
    EXPECT_EQ(notes[0], points + ": reference = mean of " + averaged + " in metres, " + frames_note);
  }
}

}  // namespace bws::datasets::test
