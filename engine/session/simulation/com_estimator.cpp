#include "session/simulation/com_estimator.hpp"

#include "core/error.hpp"
#include "core/rotation.hpp"
#include "estimation/model_file.hpp"
#include "core/sha256.hpp"

#include <algorithm>
#include <cmath>

namespace bws::session {

ComEstimator::ComEstimator(const std::string& model_path, double height_m, double leg_ratio, bool deterministic)
    : height_m_(height_m), leg_ratio_(leg_ratio), deterministic_(deterministic) {
  install(stage_model(model_path));
  features_.resize(static_cast<size_t>(estimation::kCyclePoints * estimation::kInputFeatures));
  latency_s_.reserve(4096);
}

StagedModel stage_model(const std::string& model_path) {
  StagedModel staged;
  staged.model = estimation::load_model(model_path);  // throws naming the file
  const std::string hash = file_sha256_hex(model_path);
  const auto slash = model_path.find_last_of('/');
  staged.id = (slash == std::string::npos ? model_path : model_path.substr(slash + 1)) + "@sha256:" + hash;
  return staged;
}

void ComEstimator::install(StagedModel&& staged) {
  worker_ = std::make_unique<estimation::EstimatorWorker>(staged.model);
  model_id_ = std::move(staged.id);
  result_ = worker_->make_prediction();
  msg_.model_id = model_id_;
}

void ComEstimator::swap_model(const std::string& model_path) { swap_model(stage_model(model_path)); }

void ComEstimator::swap_model(StagedModel&& staged) {
  install(std::move(staged));
  // A prediction still in flight belonged to the old worker; the next cycle
  // end submits to the new model.
  pending_seq_ = 0;
  ++swaps_;
}

void ComEstimator::on_cycle(const kinematics::GaitCycle& c, double speed_mps, int64_t utime) {
  for (int i = 0; i < estimation::kCyclePoints; ++i) {
    float* f = &features_[static_cast<size_t>(i) * estimation::kInputFeatures];
    f[0] = static_cast<float>(leg_ratio_);
    f[1] = static_cast<float>(speed_mps);
    f[2] = static_cast<float>(deg(c.hip_flexion[i]));
    f[3] = static_cast<float>(deg(c.knee_flexion[i]));
  }
  submitted_at_ = std::chrono::steady_clock::now();
  const uint64_t seq = worker_->submit(features_.data(), c.index);
  if (seq == 0) return;  // the worker was copying the previous one; the next cycle will be submitted
  pending_seq_ = seq;
  pending_cycle_ = c.index + 1;
  pending_start_s_ = c.t_end_s - sensing_latency_s_;
  pending_duration_s_ = c.duration_s;
  msg_.side = static_cast<int8_t>(index(c.side));
  if (deterministic_) {
    if (!worker_->wait_for(seq, 5.0, result_))
      throw Error("estimation: the LSTM worker gave no prediction for cycle " + std::to_string(pending_cycle_) +
                  " within 5 s");
    take(result_, utime);
  }
}

void ComEstimator::take(const estimation::Prediction& p, int64_t utime) {
  const double latency = std::chrono::duration<double>(std::chrono::steady_clock::now() - submitted_at_).count();
  if (!p.ok) throw Error("estimation: " + p.error);
  latency_s_.push_back(latency);
  max_latency_s_ = std::max(max_latency_s_, latency);
  if (p.info.speed_clamped) ++speed_clamped_;
  msg_.utime = utime;
  msg_.cycle_index = static_cast<int32_t>(pending_cycle_);
  msg_.body_height_m = height_m_;
  msg_.duration_s = pending_duration_s_;
  for (int i = 0; i < estimation::kCyclePoints; ++i) msg_.height_norm[i] = p.com_over_height[static_cast<size_t>(i)];
  for (int i = 0; i < estimation::kCyclePoints - 1; ++i) msg_.dt_s[i] = pending_duration_s_ / estimation::kCyclePoints;
  have_active_ = true;
  active_start_s_ = pending_start_s_;
  active_duration_s_ = pending_duration_s_;
  pending_seq_ = 0;
  ++predictions_;
}

const com_prediction_t* ComEstimator::poll(int64_t utime) {
  if (deterministic_) {
    if (pending_seq_ != 0 || predictions_ == 0) return nullptr;
    // Published once, on the tick after on_cycle() took it.
    if (msg_.utime == utime) return &msg_;
    return nullptr;
  }
  if (pending_seq_ == 0 || !worker_->poll(result_) || result_.seq != pending_seq_) return nullptr;
  take(result_, utime);
  return &msg_;
}

void ComEstimator::score(double t_s, double true_com_m) {
  if (!have_active_ || t_s < active_start_s_) return;
  // Point i sits at i/100 of the predicted duration; beyond point 99 the last value holds.
  const double u = (t_s - active_start_s_) / active_duration_s_ * estimation::kCyclePoints;
  if (u > estimation::kCyclePoints) return;  // the cycle ran longer than predicted; the next prediction takes over
  double v;
  if (u >= estimation::kCyclePoints - 1) {
    v = msg_.height_norm[estimation::kCyclePoints - 1];
  } else {
    const int j = static_cast<int>(u);
    const double w = u - j;
    v = (1 - w) * msg_.height_norm[j] + w * msg_.height_norm[j + 1];
  }
  const double err = v * height_m_ - true_com_m;
  sum_sq_m_ += err * err;
  max_err_m_ = std::max(max_err_m_, std::abs(err));
  ++n_scored_;
}

double ComEstimator::rmse_mm() const { return n_scored_ ? std::sqrt(sum_sq_m_ / n_scored_) * 1e3 : std::nan(""); }

double ComEstimator::median_latency_ms() const {
  if (latency_s_.empty()) return std::nan("");
  std::vector<double> v = latency_s_;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2] * 1e3;
}

}  // namespace bws::session
