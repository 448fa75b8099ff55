#include "estimation/worker.hpp"

#include "core/thread_role.hpp"

#include <chrono>

namespace bws::estimation {

EstimatorWorker::EstimatorWorker(const LstmModel& model)
    : predictor_(model),
      n_in_(static_cast<size_t>(model.arch.steps * model.arch.inputs)),
      n_out_(static_cast<size_t>(model.arch.steps * model.arch.outputs)) {
  in_slot_.resize(n_in_);
  out_slot_ = make_prediction();
  out_slot_.error.reserve(256);
  thread_ = std::thread([this] { run(); });
}

EstimatorWorker::~EstimatorWorker() {
  {
    std::lock_guard<std::mutex> lk(in_mu_);
    quit_ = true;
  }
  in_cv_.notify_one();
  thread_.join();
}

Prediction EstimatorWorker::make_prediction() const {
  Prediction p;
  p.com_over_height.resize(n_out_);
  p.error.reserve(256);
  return p;
}

uint64_t EstimatorWorker::submit(const float* features, int64_t cycle) {
  std::unique_lock<std::mutex> lk(in_mu_, std::try_to_lock);
  if (!lk.owns_lock()) return 0;
  std::copy(features, features + n_in_, in_slot_.begin());
  in_cycle_ = cycle;
  in_seq_ = ++next_seq_;
  const uint64_t s = in_seq_;
  lk.unlock();
  in_cv_.notify_one();
  return s;
}

void EstimatorWorker::run() {
  yield_to_control(kEstimatorPriority);  // core/thread_role.hpp: the control thread comes first
  std::vector<float> x(n_in_);
  Prediction work = make_prediction();
  uint64_t done = 0;
  for (;;) {
    {
      std::unique_lock<std::mutex> lk(in_mu_);
      in_cv_.wait(lk, [&] { return quit_ || in_seq_ > done; });
      if (quit_) return;
      std::copy(in_slot_.begin(), in_slot_.end(), x.begin());
      work.seq = in_seq_;
      work.cycle = in_cycle_;
    }
    done = work.seq;
    const auto t0 = std::chrono::steady_clock::now();
    try {
      work.info = predictor_.predict(x.data(), work.com_over_height.data());
      work.ok = true;
      work.error.clear();
    } catch (const std::exception& e) {
      work.ok = false;
      work.error = e.what();
    }
    work.compute_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    {
      std::lock_guard<std::mutex> lk(out_mu_);
      std::swap(out_slot_, work);  // buffers keep their capacity on both sides
    }
    out_cv_.notify_all();
  }
}

namespace {
void copy_prediction(const Prediction& from, Prediction& to) {
  to.seq = from.seq;
  to.cycle = from.cycle;
  to.info = from.info;
  to.ok = from.ok;
  to.error.assign(from.error);
  to.com_over_height.assign(from.com_over_height.begin(), from.com_over_height.end());
  to.compute_s = from.compute_s;
}
}  // namespace

bool EstimatorWorker::poll(Prediction& out) {
  std::unique_lock<std::mutex> lk(out_mu_, std::try_to_lock);
  if (!lk.owns_lock() || out_slot_.seq <= out.seq) return false;
  copy_prediction(out_slot_, out);
  return true;
}

bool EstimatorWorker::wait_for(uint64_t seq, double timeout_s, Prediction& out) {
  std::unique_lock<std::mutex> lk(out_mu_);
  if (!out_cv_.wait_for(lk, std::chrono::duration<double>(timeout_s), [&] { return out_slot_.seq >= seq; }))
    return false;
  copy_prediction(out_slot_, out);
  return true;
}

}  // namespace bws::estimation
