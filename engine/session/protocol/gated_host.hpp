#pragma once
// GatedHost: a ScriptHost for a script on its own thread (script_thread.hpp).
// Every call takes the session gate (session/control/session_gate.hpp), so it
// lands between the session's ticks, and forwards to the host that does the
// work (SessionHost). After close() every call fails with a Lua error,
// without touching the gate or the host: a script that returns from a long
// library call after its session ended finds nothing left to reach.
//
// Threading: calls from the script thread, or from the session thread
// itself (a batch run steps its script there: it holds the gate already and
// calls straight through); close() from the session thread while it holds
// the gate.

#include "core/error.hpp"
#include "lua/script_host.hpp"
#include "session/control/session_gate.hpp"

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace bws::session {

class GatedHost final : public lua::ScriptHost {
 public:
  // prepare: reads a model file for swap_model outside the gate (any
  // thread, no session state; prepare_model_file for a SessionHost). Without
  // it a swap reads the file under the gate.
  using ModelPreparer = std::function<std::unique_ptr<lua::PreparedModel>(const std::string&)>;
  GatedHost(lua::ScriptHost& inner, control::SessionGate& gate, ModelPreparer prepare = {})
      : inner_(inner), gate_(gate), prepare_(std::move(prepare)) {}

  // Session thread, holding the gate: from now on nothing is forwarded. The
  // first reason stays (a script thread may be reading it once closed).
  void close(std::string why) {
    if (closed_.load()) return;
    why_ = std::move(why);
    closed_.store(true);
  }
  bool closed() const { return closed_.load(); }

  // Runs `f` under the gate unless closed; false when closed. The script
  // thread's own session work (publishing its status after a job) uses it.
  template <class F>
  bool with_gate(F&& f) {
    if (closed_.load()) return false;
    if (gate_.held_here()) {
      f();
      return true;
    }
    std::lock_guard<control::SessionGate> hold(gate_);
    if (closed_.load()) return false;  // closed while this call waited for the gate
    f();
    return true;
  }

  double now_s() const override { return call([&] { return inner_.now_s(); }); }
  lua::SessionInfo session() const override { return call([&] { return inner_.session(); }); }
  lua::SubjectInfo subject() const override { return call([&] { return inner_.subject(); }); }
  std::vector<lua::ImuStatus> imus() const override { return call([&] { return inner_.imus(); }); }
  lua::JointAngles joint_angles() const override { return call([&] { return inner_.joint_angles(); }); }
  int cycles_completed(const std::string& side) const override {
    return call([&] { return inner_.cycles_completed(side); });
  }
  std::string model_name() const override { return call([&] { return inner_.model_name(); }); }
  lua::PredictionInfo prediction() const override { return call([&] { return inner_.prediction(); }); }
  // Reads the file first, on this thread, then hands the model over under the
  // gate: the session never waits for the read (docs/scripting.md). On the
  // session thread itself (a batch run) it goes straight through.
  void swap_model(const std::string& path) override {
    if (!prepare_ || gate_.held_here()) return call([&] { inner_.swap_model(path); });
    if (closed_.load()) refuse();
    std::unique_ptr<lua::PreparedModel> prepared = prepare_(path);  // throws naming the file
    call([&] { inner_.swap_prepared_model(path, std::move(prepared)); });
  }
  lua::LiftStatus lift() const override { return call([&] { return inner_.lift(); }); }
  lua::Granted set_lift_mode(const std::string& mode) override { return call([&] { return inner_.set_lift_mode(mode); }); }
  lua::Granted set_support_ratio(double r) override { return call([&] { return inner_.set_support_ratio(r); }); }
  lua::Granted set_beta(double b) override { return call([&] { return inner_.set_beta(b); }); }
  lua::Granted set_height_offset(double m) override { return call([&] { return inner_.set_height_offset(m); }); }
  lua::GainsInfo gains() const override { return call([&] { return inner_.gains(); }); }
  lua::Granted set_gains(const lua::GainsInfo& g) override { return call([&] { return inner_.set_gains(g); }); }
  double treadmill_speed() const override { return call([&] { return inner_.treadmill_speed(); }); }
  lua::Granted set_treadmill_speed(double mps, double ramp) override {
    return call([&] { return inner_.set_treadmill_speed(mps, ramp); });
  }
  void phase(const std::string& name) override { call([&] { inner_.phase(name); }); }
  void mark(const std::string& label) override { call([&] { inner_.mark(label); }); }
  void annotate(const std::string& text) override { call([&] { inner_.annotate(text); }); }
  void capture_start(const std::string& segment) override { call([&] { inner_.capture_start(segment); }); }
  void capture_stop() override { call([&] { inner_.capture_stop(); }); }
  void log(const std::string& text) override { call([&] { inner_.log(text); }); }
  void report_clip(const std::string& command, const lua::Granted& g) override {
    call([&] { inner_.report_clip(command, g); });
  }

 private:
  // Throws (a Lua error in the calling script) once closed.
  template <class F>
  auto call(F&& f) const -> decltype(f()) {
    if (closed_.load()) refuse();
    if (gate_.held_here()) return f();
    std::lock_guard<control::SessionGate> hold(gate_);
    if (closed_.load()) refuse();
    return f();
  }
  [[noreturn]] void refuse() const { throw Error("the script was stopped: " + why_); }

  lua::ScriptHost& inner_;
  control::SessionGate& gate_;
  ModelPreparer prepare_;
  std::atomic<bool> closed_{false};
  std::string why_;  // written before closed_ is set, read after it is seen
};

}  // namespace bws::session
