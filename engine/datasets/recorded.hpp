#pragma once
// Datasets from recorded data (docs/datasets.md "Recorded data"): the
// kinematics pipeline's cycles plus a reference CoM / pelvis-height channel,
// paired by pair_cycles() exactly as the cohort is.
//
//  (a) a `bws kinematics` output CSV (time_s, hip/knee flexion per side, deg),
//      an OpenSim .mot of joint angles, a C3D file or a Vicon Nexus export
//      with Plug-in Gait's angles (flexion_table.hpp),
//      + a reference CSV `time_s,com_height_m` (or, of a C3D file or Nexus
//      export, the CentreOfMass Z, the hip joint centres' or the pelvis
//      markers': ReferencePoint), with the subject's height, leg length, speed
//      and side given;
//  (b) a session folder written by `bws simulate`: cycles recomputed from
//      csv/BWS_JOINTS.csv, reference csv/BWS_TRUTH.csv com_height_m, subject
//      parameters from manifest.json;
//  (c) gaittoolbox S02: Vicon-derived hip/knee flexion (identity sensor-to-
//      segment), reference PELV_3 [m]; leg length, body height and speed
//      estimated from the Vicon markers (GaittoolboxInfo says how).
// Errors: bws::Error naming file and line (missing file or column, a cell
// that is not a number, time not increasing) or the bad parameter.

#include "core/types.hpp"
#include "estimation/dataset.hpp"
#include "kinematics/readers.hpp"

#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace bws::datasets {

// Which height of a C3D file or Nexus export is the reference (`bws dataset
// from-kinematics --reference-point`): the mean Z of the points named, in
// the frames where all of them were seen.
enum class ReferencePoint {
  CentreOfMass,     // Plug-in Gait's CentreOfMass output: whole-body, above the mid-hip
  HipJointCentres,  // LHJC and RHJC (Plug-in Gait's modelled hip joint centres): the mid-hip height
                    // the walker and the lift use
  PelvisMarkers,    // LASI, RASI, LPSI, RPSI: the pelvis markers every gait-lab marker set has
};

struct RecordedSubject {
  int32_t subject = 0;
  double height_m = 0;      // body height
  double leg_length_m = 0;  // standing hip-joint-centre height
  double speed_mps = 0;     // belt speed
  Side side = Side::Right;  // the non-paretic side whose cycles are used
  estimation::SubjectProfile profile = estimation::SubjectProfile::Recorded;
  double min_start_s = -std::numeric_limits<double>::infinity();  // skip cycles starting earlier
  ReferencePoint reference_point = ReferencePoint::CentreOfMass;  // of a C3D or Nexus reference
  void validate() const;  // throws naming the bad field and value
};

// angles_csv: any file read_flexion() reads (flexion_table.hpp: the
// kinematics CSV, or an OpenSim .mot of joint angles); how its units and
// knee sign were read, and a cut-off last row of either file, is appended to
// *notes; the angle notes are also recorded in the header.
estimation::Dataset dataset_from_kinematics_csv(const std::string& angles_csv, const std::string& reference_csv,
                                                const RecordedSubject& subject,
                                                std::vector<std::string>* notes = nullptr);

struct SessionOptions {
  int32_t subject = 0;
  std::optional<Side> side;     // default: opposite of the manifest's paretic_side (also for healthy)
  double skip_walking_s = 3.0;  // cycles starting within this of walking onset are not used (start-up ramp)
};
// *notes (if given) gets a warning for each csv/ file that ends inside a row
// (a session cut off by a crash); that row is left out.
estimation::Dataset dataset_from_session(const std::string& session_dir, const SessionOptions& opt = {},
                                         std::vector<std::string>* notes = nullptr);

// Estimates for a gaittoolbox trial, which gives no body dimensions and walks overground.
struct GaittoolboxInfo {
  double leg_length_m = 0;     // median over the side's cycles of the max hip-joint-centre height (mid-stance)
  double height_m = 0;         // leg_length_m / 0.530 (the walker's default leg ratio, Winter's proportions)
  double mean_speed_mps = 0;   // mean over the pairs of the per-cycle pelvis horizontal speed
  double pelv_above_hjc_m = 0; // mean PELV_3 - mean hip-joint-centre height (PELV is not the HJC midpoint)
  int cycles = 0;              // cycles detected on the side
};
estimation::Dataset dataset_from_gaittoolbox(const kinematics::GaittoolboxTrial& trial, Side side,
                                             int32_t subject = 0, GaittoolboxInfo* info = nullptr);

}  // namespace bws::datasets
