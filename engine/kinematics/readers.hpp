#pragma once
// Readers for IMU recordings people already have, all giving an ImuRecording
// (recording.hpp) with the shared validity and timing checks applied.
//
//  * OpenSense / OpenSim .sto quaternion tables: header up to `endheader`,
//    then a tab-separated table whose first column is time and whose cells are
//    "w,x,y,z". Columns pelvis_imu, femur_r_imu, tibia_r_imu, femur_l_imu,
//    tibia_l_imu are used (thigh = femur, shank = tibia); others are ignored.
//  * The bws IMU CSV (docs/kinematics.md): header
//      time_s,pelvis_qw,pelvis_qx,pelvis_qy,pelvis_qz,thigh_r_qw,...,shank_l_qz
//    (segment names from bws::segment_name), quaternions sensor-to-world,
//    scalar first; columns found by name. write_imu_csv writes the same
//    format (a one-leg recording: the worn sensors' columns only).
//  * The gaittoolbox S02 recording (../shared/data/real/gaittoolbox-S02):
//    rawimu/ (whole 25 s recording, Xsens world frame), imu/ (the clip; its
//    orientations are numerically identical to raw rows 1119..2073, so also
//    in the Xsens world frame, whatever its README says) and vicon/ segment orientations converted to bws segment
//    frames, so reference joint angles come from the same joint_angles().
//
// A recording of the waist and one leg (the other leg's columns or files
// absent) is read with ImuRecording::worn saying so (recording.hpp); any
// other incomplete set is refused by worn_sensors.
//
// Errors (bws::Error, message "file:line: reason"): file missing or empty, a
// missing required column, a truncated row, a cell that is not a number, time
// going backwards. NaN or non-unit quaternions flag that sensor's sample.

#include "kinematics/marker_events.hpp"
#include "kinematics/recording.hpp"

#include <array>
#include <string>
#include <vector>

namespace bws::kinematics {

ImuRecording read_sto(const std::string& path, FramesNeeded needed = FramesNeeded::AtLeastTwo);
ImuRecording read_imu_csv(const std::string& path, FramesNeeded needed = FramesNeeded::AtLeastTwo);
void write_imu_csv(const std::string& path, const ImuRecording& rec);
// Dispatches on the extension: .sto -> read_sto, otherwise read_imu_csv.
ImuRecording read_imu_file(const std::string& path, FramesNeeded needed = FramesNeeded::AtLeastTwo);

// One file per sensor, as Xsens MT Manager and Xsens DOT export them and the
// gaittoolbox keeps them: `//` comment lines, then a header row and rows
// separated by commas, tabs or semicolons (detected from the header). The
// orientation (sensor to world) is the first complete set of, in this order:
// a quaternion, scalar first (Quat_q0..Quat_q3, Quat_W..Quat_Z, ori_1..ori_4
// or qw,qx,qy,qz); a rotation matrix (Mat[1][1]..Mat[3][3], Mat[r][c] =
// R_GS(r,c)); Xsens Euler angles in degrees (Roll,Pitch,Yaw or
// Euler_X..Euler_Z; R_GS = Rz(yaw) Ry(pitch) Rx(roll)). A "Coordinate
// system: ENU|NED|NWU" comment names the file's world, which is turned to
// the bws world (z up); without one it is taken as z up. Time, the
// same way in all the files:
//   - a time_s column [s]: the files go row for row, at the same times;
//   - a PacketCounter column (16-bit, wraps): the sensors of one recording
//     share it, so samples are matched by packet, files may start at
//     different packets, frames cover the packets all the files span, and a
//     packet missing from one file flags that sensor's sample;
//   - neither: row for row, t = row / rate.
// The rate (not needed with time_s): rate_hz, or 0 to take it from an
// "Update Rate: 100.0Hz" (Xsens) or "fs=100" (gaittoolbox) comment line,
// which all the files must then agree on. Errors name the file and line.
// A one-leg recording gives "" for the other leg's two files.
ImuRecording read_sensor_files(const std::array<std::string, kNumSegments>& files, double rate_hz = 0,
                               FramesNeeded needed = FramesNeeded::AtLeastTwo);

// A gaittoolbox trial (the gait-tech/gaittoolbox data layout, e.g. its S02
// sample): in one folder, vicon/<T>.csv (Vicon, 100 Hz), imu/<T>-<sensor>.csv
// (the IMU clip of the same samples, sensors Pelvis, R_UpLeg, R_LowLeg,
// L_UpLeg, L_LowLeg, R_LowLeg2, L_LowLeg2, ...) and rawimu/<T>-000_<id>.txt
// (the whole recording, Xsens MT Manager, standing window included).
// find_gaittoolbox_trial finds T (the only trial in vicon/, or imu/ when there
// is no vicon/, or the one named; several and none named is refused, asking
// for the --trial both commands that read a trial folder take) and, since sensor ids differ from subject
// to subject, which raw file is which sensor's and where the clip starts in
// it, by matching gyroscope rows: the clip's gyro rows are its raw file's,
// digit for digit (checked on S02, where the clip is raw rows 1119-2073, and
// the raw and clip gyro rows match for one id per sensor and no other).
inline constexpr int kGaittoolboxSensors = 7;
inline constexpr std::array<const char*, kGaittoolboxSensors> kGaittoolboxSensorNames{
    "Pelvis", "R_UpLeg", "R_LowLeg", "L_UpLeg", "L_LowLeg", "R_LowLeg2", "L_LowLeg2"};
struct GaittoolboxTrial {
  std::string dir, name;
  std::string vicon;                                          // "" when there is no vicon/<T>.csv
  std::array<std::string, kGaittoolboxSensors> clip, raw;     // "" when absent / not matched
  long clip_rows = 0;                                         // rows of the pelvis clip; 0 without raw files
  long clip_first_raw_row = -1;                               // data row of the raw files; -1: no raw files
};
GaittoolboxTrial find_gaittoolbox_trial(const std::string& dir, const std::string& name = "");
// The trial names T in dir, sorted (from vicon/, else imu/).
std::vector<std::string> gaittoolbox_trial_names(const std::string& dir);
// S02 wears two shank sensors per side, LowLeg and LowLeg2; `shank` picks
// which pair fills Segment::ShankR/ShankL. The readers are read_sensor_files
// of the five files (100 Hz); a sensor without its file is refused by name,
// unless the trial holds neither sensor of that leg (no clip, no raw file): a
// recording of the other leg (ImuRecording::worn).
enum class GaittoolboxShank { LowLeg, LowLeg2 };
ImuRecording read_gaittoolbox_raw(const GaittoolboxTrial& trial,  // t = (PacketCounter - first) / 100 Hz
                                  GaittoolboxShank shank = GaittoolboxShank::LowLeg);
ImuRecording read_gaittoolbox_clip(const GaittoolboxTrial& trial,  // t = row / 100 Hz
                                   GaittoolboxShank shank = GaittoolboxShank::LowLeg);
// Vicon segment orientations (qRPV, qRTH, qRSK, qLTH, qLSK) as segment-to-world
// quaternions in the bws segment frame (x right, y forward, z up), stored in
// ImuFrame::q_ws so an identity calibration yields the reference joint angles.
// The Vicon segment frames have x forward, y to the subject's left and z along
// the segment toward proximal (worked out from the joint-centre markers: the
// hip-to-knee vector is +z in every thigh frame, the right-to-left hip vector
// is +y in the pelvis frame), so q_bws = q_vicon * Rz(-90 deg).
ImuRecording read_gaittoolbox_vicon(const GaittoolboxTrial& trial);
// Vicon marker positions of the same clip (t = row / 100 Hz, metres, z up):
// PELV as the pelvis, the ankle joint centres RTIO/LTIO standing in for heel
// markers (the file has none), RTOE/LTOE as the toes.
std::vector<MarkerFrame> read_gaittoolbox_markers(const GaittoolboxTrial& trial);

}  // namespace bws::kinematics
