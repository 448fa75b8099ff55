#pragma once
// A session driver for lift tests and benchmarks: LiftSession requests at
// fixed session times, finished at finish_s. Subclasses observe every sample
// (observe()), e.g. to record the plant's truth.

#include "hardware/sim/sim_rig.hpp"
#include "session/simulation/lift_session.hpp"
#include "session/simulation/session_driver.hpp"

#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace bws::test {

// The lift of these sessions: the simulated rig, a strategy, r and scheduled
// faults ("name@seconds", as `bws simulate --fault`).
inline session::LiftSessionOptions sim_rig_lift(session::Strategy strategy, double support_ratio,
                                                const std::vector<std::string>& faults = {}) {
  session::LiftSessionOptions lift;
  lift.strategy = strategy;
  lift.support_ratio = support_ratio;
  lift.make_plant = sim::make_sim_rig;
  for (const auto& f : faults) lift.faults.push_back(session::parse_scheduled_fault(f));
  return lift;
}

struct ScheduledRequest {
  double t_s;
  std::function<void(session::LiftSession&)> act;
};

class ScheduleDriver : public session::SessionDriver {
 public:
  ScheduleDriver(std::vector<ScheduledRequest> steps, double finish_s)
      : steps_(std::move(steps)), finish_s_(finish_s) {}
  void start(session::SessionControl&) override {}
  void on_sample(session::SessionControl& s) override {
    session::LiftSession* lift = s.lift();
    if (!lift) return;
    while (next_ < steps_.size() && steps_[next_].t_s <= s.now_s()) steps_[next_++].act(*lift);
    observe(s, *lift);
    if (s.now_s() >= finish_s_) finished_ = true;
  }
  void on_cycle(session::SessionControl&, const kinematics::GaitCycle&, bool) override {}
  void on_safety(session::SessionControl&, const safety_state_t&) override {}
  bool finished() const override { return finished_; }
  void end(session::SessionControl&, const std::string&) override {}

 protected:
  virtual void observe(session::SessionControl&, session::LiftSession&) {}

 private:
  std::vector<ScheduledRequest> steps_;
  size_t next_ = 0;
  double finish_s_;
  bool finished_ = false;
};

}  // namespace bws::test
