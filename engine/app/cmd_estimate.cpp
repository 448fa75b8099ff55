// bws estimate: next-cycle CoM height predictions from hip and knee angles.
//
// Reads the non-paretic side's hip and knee flexion, cuts cycles exactly as
// `bws kinematics` does (the same online segmenter, so cycle numbers match),
// and when cycle k ends predicts cycle k+1 with the LSTM, on the assumption
// that k+1 lasts as long as k. Output (fixed interface):
//   time_s,cycle,com_height_m
// one row per input sample from cycle 1 on, the 100 predicted points
// interpolated in time; past the predicted duration the last value holds.
#include "app/cli.hpp"
#include "app/commands.hpp"
#include "core/error.hpp"
#include "core/text.hpp"
#include "core/rotation.hpp"
#include "datasets/flexion_table.hpp"
#include "datasets/pairing.hpp"
#include "estimation/model_file.hpp"
#include "estimation/predictor.hpp"
#include "motion/prediction_check.hpp"
#include "kinematics/segmentation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <vector>

namespace bws::app {
namespace {

// A prediction covers one cycle: start time, the duration it assumes, 100 points.
struct Prediction {
  int cycle = 0;
  double start_s = 0, duration_s = 0;
  std::vector<float> com_over_height;
};

}  // namespace

int cmd_estimate(const std::vector<std::string>& argv) {
  const Args args("estimate",
                  "Predicts the CoM height of each next gait cycle from the previous one (VCHA LSTM).\n"
                  "FILE: CSV with time_s,hip_flexion_deg,knee_flexion_deg of the non-paretic side (flexion\n"
                  "positive, >= 50 Hz), the output of `bws kinematics`, an OpenSim .mot/.sto of joint angles\n"
                  "(time, hip_flexion_r, knee_angle_r; inverse kinematics output, `bws export --mot`), or a\n"
                  "C3D file or Vicon Nexus CSV export with Plug-in Gait's RHipAngles/RKneeAngles, with --side\n"
                  "choosing the columns.\n"
                  "Output: time_s,cycle,com_height_m, one row per input sample from cycle 1 on.",
                  {
                      {"speed", "M/S", "walking (belt) speed", ""},
                      {"height", "M", "body height", ""},
                      {"leg-length", "M", "leg length: standing hip-joint-centre height", ""},
                      {"side", "r|l", "side whose angles are used (the non-paretic side)", "r"},
                      {"model", "PATH", "LSTM model file", BWS_DEFAULT_MODEL},
                      {"out", "OUT.csv", "output CSV", ""},
                  },
                  {"FILE"}, argv);
  if (args.print_help_if_requested()) return 0;
  for (const char* required : {"speed", "height", "leg-length", "out"})
    if (!args.has(required)) throw UsageError(std::string("estimate: --") + required + " is required");
  const double speed = args.number_in("speed", 0.05, 5.0);
  const double height = args.number_in("height", 0.5, 2.5);
  const double leg = args.number_in("leg-length", 0.2, 1.5);
  if (leg >= height) throw UsageError("estimate: --leg-length must be shorter than --height");
  const std::string side_text = args.str("side");
  if (side_text != "r" && side_text != "l") throw UsageError("estimate: --side must be r or l, got '" + side_text + "'");
  const Side side = side_text == "r" ? Side::Right : Side::Left;
  const std::string& path = args.positional(0);

  const estimation::LstmModel model = estimation::load_model(args.str("model"));
  estimation::LstmPredictor predictor(model);
  const datasets::FlexionSeries a = datasets::read_flexion(path, side);
  for (const std::string& note : a.notes) std::fprintf(stderr, "bws estimate: %s\n", terminal_safe(note).c_str());
  const double rate = datasets::series_rate_hz(a.t_s, path);
  // Which columns were read: a file of several forms and sides (a Nexus
  // export, a kinematics output) is easy to point at the wrong side.
  std::printf("%s: %s and %s, %zu samples at %.4g Hz\n", terminal_safe(path).c_str(),
              terminal_safe(a.hip_column).c_str(), terminal_safe(a.knee_column).c_str(), a.t_s.size(), rate);

  // Segment with the online segmenter, one sample at a time (as `bws kinematics`).
  kinematics::GaitSegmenter segmenter(rate);
  kinematics::AngleSample sample{};
  std::vector<Prediction> predictions;
  std::vector<float> features(estimation::kCyclePoints * estimation::kInputFeatures);
  bool warned_speed = false;
  const int si = index(side);
  for (size_t i = 0; i < a.t_s.size(); ++i) {
    sample.t_s = a.t_s[i];
    const bool hip_ok = std::isfinite(a.hip_deg[i]), knee_ok = std::isfinite(a.knee_deg[i]);
    sample.hip_valid = {false, false};
    sample.knee_valid = {false, false};
    sample.hip_valid[si] = hip_ok;
    sample.knee_valid[si] = knee_ok;
    if (hip_ok) sample.angles.hip[si].flexion = rad(a.hip_deg[i]);
    if (knee_ok) sample.angles.knee[si].flexion = rad(a.knee_deg[i]);
    segmenter.push(sample);
    for (int c = 0; c < segmenter.n_cycles(); ++c) {
      const kinematics::GaitCycle& cyc = segmenter.cycle(c);
      if (cyc.side != side) continue;
      for (int p = 0; p < estimation::kCyclePoints; ++p) {
        float* f = &features[static_cast<size_t>(p) * estimation::kInputFeatures];
        f[0] = static_cast<float>(leg / height);
        f[1] = static_cast<float>(speed);
        f[2] = static_cast<float>(deg(cyc.hip_flexion[p]));
        f[3] = static_cast<float>(deg(cyc.knee_flexion[p]));
      }
      Prediction pred{cyc.index + 1, cyc.t_end_s, cyc.duration_s, {}};
      const estimation::PredictInfo info = predictor.predict(features, pred.com_over_height);
      // What the lift would refuse (motion/prediction_check.hpp) is not an
      // estimate either: a model that says so does not fit this input.
      const motion::PredictionBand band;
      for (size_t p = 0; p < pred.com_over_height.size(); ++p) {
        const double h = pred.com_over_height[p];
        if (!(h >= band.height_norm_min && h <= band.height_norm_max)) {
          char buf[256];
          std::snprintf(buf, sizeof buf,
                        ": cycle %d: model %s predicts a CoM height of %g body heights at point %zu, outside the "
                        "plausible %.2f..%.2f; the model does not fit this input",
                        pred.cycle, args.str("model").c_str(), h, p, band.height_norm_min, band.height_norm_max);
          throw Error(path + buf);
        }
      }
      if (info.speed_clamped && !warned_speed) {
        std::fprintf(stderr, "bws estimate: warning: --speed %.2f m/s is outside the model's trained range "
                             "%.2f..%.2f m/s; predicting at %.2f m/s\n",
                     speed, predictor.speed_min_mps(), predictor.speed_max_mps(), info.speed_used_mps);
        warned_speed = true;
      }
      predictions.push_back(std::move(pred));
    }
  }
  if (predictions.empty())
    throw Error(path + ": no complete gait cycle found on side " + side_text +
                " (need at least two hip-flexion peaks in " + a.hip_column + ")");

  std::ofstream out(args.str("out"));
  if (!out) throw Error(args.str("out") + ": cannot open for writing");
  out << "time_s,cycle,com_height_m\n";
  size_t p = 0;
  long rows = 0;
  char line[96];
  for (size_t i = 0; i < a.t_s.size(); ++i) {
    const double t = a.t_s[i];
    if (t < predictions.front().start_s) continue;
    while (p + 1 < predictions.size() && t >= predictions[p + 1].start_s) ++p;
    const Prediction& pr = predictions[p];
    // Point j of the prediction sits at start + j/100 of the assumed duration.
    const double u = (t - pr.start_s) / pr.duration_s * estimation::kCyclePoints;
    double v;
    if (u >= estimation::kCyclePoints - 1) {
      v = pr.com_over_height.back();
    } else {
      const int j = static_cast<int>(std::floor(u));
      const double w = u - j;
      v = (1.0 - w) * pr.com_over_height[j] + w * pr.com_over_height[j + 1];
    }
    std::snprintf(line, sizeof line, "%.6f,%d,%.6f\n", t, pr.cycle, v * height);
    out << line;
    ++rows;
  }
  out.flush();
  if (!out) throw Error(args.str("out") + ": write failed");
  std::printf("%zu cycles predicted, %ld rows\n%s\n", predictions.size(), rows, args.str("out").c_str());
  return 0;
}

}  // namespace bws::app
