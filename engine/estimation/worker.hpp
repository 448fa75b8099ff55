#pragma once
// EstimatorWorker: the LSTM on its own thread, so that prediction never runs
// inside the control tick (DESIGN §3).
//
// Inputs : submit(features, cycle) from the session when cycle k ends —
//          non-blocking and allocation-free: it try-locks a preallocated slot
//          and returns false if the worker is copying it right now (retry on
//          the next tick). A newer submission replaces one not yet started.
// Outputs: poll(out) — non-blocking: try-locks the result slot and copies the
//          newest finished prediction if it is newer than the last one polled.
// The destructor stops and joins the thread.

#include "estimation/model.hpp"
#include "estimation/predictor.hpp"

#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace bws::estimation {

struct Prediction {
  uint64_t seq = 0;    // 1, 2, ... in submission order; 0 = none yet
  int64_t cycle = -1;  // the caller's cycle number k (prediction is for k+1)
  PredictInfo info;
  bool ok = false;     // false: error holds the predictor's message
  std::string error;
  std::vector<float> com_over_height;  // steps * outputs
  double compute_s = 0;                // wall time of the prediction (diagnostics)
};

class EstimatorWorker {
 public:
  explicit EstimatorWorker(const LstmModel& model);
  ~EstimatorWorker();
  EstimatorWorker(const EstimatorWorker&) = delete;
  EstimatorWorker& operator=(const EstimatorWorker&) = delete;

  // features: steps*inputs raw floats. Returns the sequence number given to
  // this submission, or 0 if the slot was busy (nothing submitted).
  uint64_t submit(const float* features, int64_t cycle);
  // Copies the newest finished prediction into out if newer than out.seq;
  // returns whether it did. out must have been made by make_prediction()
  // (sized buffers) for the copy to be allocation-free. Never blocks.
  bool poll(Prediction& out);
  // Blocking wait (tests, offline tools, not the control path).
  bool wait_for(uint64_t seq, double timeout_s, Prediction& out);
  Prediction make_prediction() const;

 private:
  void run();

  LstmPredictor predictor_;
  const size_t n_in_, n_out_;
  std::mutex in_mu_;
  std::condition_variable in_cv_;
  std::vector<float> in_slot_;
  int64_t in_cycle_ = -1;
  uint64_t in_seq_ = 0, next_seq_ = 0;
  bool quit_ = false;
  std::mutex out_mu_;
  std::condition_variable out_cv_;
  Prediction out_slot_;
  std::thread thread_;
};

}  // namespace bws::estimation
