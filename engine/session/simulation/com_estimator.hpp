#pragma once
// The VCHA estimation hop of a session: when a cycle of the non-paretic leg
// ends, its 100-point hip and knee flexion go to the LSTM on its worker thread
// (never inside the control tick), and the prediction of the next cycle comes
// back as a BWS_COM_PREDICTION message.
//
// Inputs : finished GaitCycles (kinematics), the subject's height and leg
//          ratio, the belt speed; in simulation, the true CoM height per sample.
// Outputs: com_prediction_t per predicted cycle; running RMSE of prediction vs
//          truth over the predicted cycles; hand-over latency (wall clock,
//          submit -> result available), the paper's 10 ms budget.
// Determinism: in as-fast-as-possible runs (`deterministic`), the session
// waits for each prediction and publishes it at the utime of the cycle end, so
// logs do not depend on thread timing; in real time it polls every tick and
// publishes when the result has arrived.

#include "bws/com_prediction_t.hpp"
#include "estimation/model.hpp"
#include "estimation/worker.hpp"
#include "kinematics/segmentation.hpp"

#include <chrono>
#include <memory>
#include <string>
#include <vector>

namespace bws::session {

// A model file read, checksummed and unpacked: the slow part of a swap, done
// on any thread (stage_model), so that the session thread only installs it.
struct StagedModel {
  estimation::LstmModel model;
  std::string id;  // "<file name>@sha256:<hex>"
};
// Throws bws::Error naming the file.
StagedModel stage_model(const std::string& model_path);

class ComEstimator {
 public:
  ComEstimator(const std::string& model_path, double height_m, double leg_ratio, bool deterministic);

  // Replaces the model between cycles (the protocol's model swap); throws
  // bws::Error naming the file, the old model stays in use then.
  void swap_model(const std::string& model_path);
  void swap_model(StagedModel&& staged);  // the same, for a model read elsewhere (cheap)
  int swaps() const { return swaps_; }

  // The source's sensing latency [s] (SampleSource::sensing_latency_s): a
  // cycle that the samples show ending at t ended at t - latency, and its
  // prediction starts there.
  void set_sensing_latency_s(double latency_s) { sensing_latency_s_ = latency_s; }

  // A cycle of the non-paretic side ended at session time utime.
  void on_cycle(const kinematics::GaitCycle& c, double speed_mps, int64_t utime);
  // Once per tick: a prediction ready to publish, or nullptr.
  const com_prediction_t* poll(int64_t utime);
  // Once per tick in simulation: the true CoM height, to score the prediction.
  void score(double t_s, double true_com_m);

  const std::string& model_id() const { return model_id_; }
  double rmse_mm() const;
  double max_error_mm() const { return max_err_m_ * 1e3; }
  long scored_samples() const { return n_scored_; }
  int predictions() const { return predictions_; }
  double max_latency_ms() const { return max_latency_s_ * 1e3; }
  double median_latency_ms() const;
  int speed_clamped() const { return speed_clamped_; }
  // Where the cycle of the latest prediction starts (the end of the cycle it
  // came from, less the sensing latency) [s].
  double active_start_s() const { return active_start_s_; }

 private:
  void install(StagedModel&& staged);
  void take(const estimation::Prediction& p, int64_t utime);

  std::unique_ptr<estimation::EstimatorWorker> worker_;
  std::string model_id_;
  double height_m_, leg_ratio_;
  bool deterministic_;
  std::vector<float> features_;
  estimation::Prediction result_;
  uint64_t pending_seq_ = 0;
  int64_t pending_cycle_ = -1;
  int swaps_ = 0;
  double pending_start_s_ = 0, pending_duration_s_ = 0;
  double sensing_latency_s_ = 0;
  std::chrono::steady_clock::time_point submitted_at_;
  com_prediction_t msg_{};
  bool have_active_ = false;
  double active_start_s_ = 0, active_duration_s_ = 0;
  std::vector<double> latency_s_;
  double max_latency_s_ = 0;
  double sum_sq_m_ = 0, max_err_m_ = 0;
  long n_scored_ = 0;
  int predictions_ = 0, speed_clamped_ = 0;
};

}  // namespace bws::session
