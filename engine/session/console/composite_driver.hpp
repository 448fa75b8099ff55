#pragma once
// CompositeDriver: two drivers steering one session, e.g. a protocol and the
// console (`bws run --console`). Every callback goes to the primary and then
// to the secondary, in that order, so within one sample the console acts
// after the protocol's step (its request is the newer one). The primary
// alone decides the end: finished(), failure() and ends_with_source() are
// the primary's.

#include "session/simulation/session_driver.hpp"

namespace bws::console {

class CompositeDriver final : public session::SessionDriver {
 public:
  CompositeDriver(session::SessionDriver& primary, session::SessionDriver& secondary)
      : primary_(primary), secondary_(secondary) {}

  void start(session::SessionControl& s) override {
    primary_.start(s);
    secondary_.start(s);
  }
  void on_sample(session::SessionControl& s) override {
    primary_.on_sample(s);
    secondary_.on_sample(s);
  }
  void on_cycle(session::SessionControl& s, const kinematics::GaitCycle& c, bool paretic) override {
    primary_.on_cycle(s, c, paretic);
    secondary_.on_cycle(s, c, paretic);
  }
  void on_safety(session::SessionControl& s, const safety_state_t& t) override {
    primary_.on_safety(s, t);
    secondary_.on_safety(s, t);
  }
  bool finished() const override { return primary_.finished(); }
  void end(session::SessionControl& s, const std::string& outcome) override {
    primary_.end(s, outcome);
    secondary_.end(s, outcome);
  }
  std::string failure() const override { return primary_.failure(); }
  bool ends_with_source() const override { return primary_.ends_with_source(); }
  bool open_ended() const override { return primary_.open_ended(); }
  bool sets_the_belt() const override { return primary_.sets_the_belt(); }

 private:
  session::SessionDriver& primary_;
  session::SessionDriver& secondary_;
};

}  // namespace bws::console
