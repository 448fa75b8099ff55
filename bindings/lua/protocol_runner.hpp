#pragma once
// Runs one protocol file (DESIGN.md §7): the main chunk as a coroutine that the
// session steps at a low rate, plus the event callbacks it registers. Waiting
// (bws.wait.*) is written in a small Lua prelude, so yields never cross a C
// call. When the script fails in any way (syntax, runtime, callback, budget,
// memory, a removed function, a yield across C), the runner goes to Error,
// keeps the message "file:line: message" and never runs script code again;
// the session then puts the supervisor in a safe state.

#include <functional>
#include <limits>
#include <memory>
#include <string>

#include "lua/sandbox.hpp"
#include "lua/script_host.hpp"

namespace bws::lua {

class ProtocolRunner {
 public:
  enum class Status { NotStarted, Running, Finished, Error };

  // math.random is seeded from host.session().seed (options.seed is
  // overridden); print goes to host.log unless options.print is set.
  explicit ProtocolRunner(ScriptHost& host, SandboxOptions options = {});
  ~ProtocolRunner();
  ProtocolRunner(const ProtocolRunner&) = delete;
  ProtocolRunner& operator=(const ProtocolRunner&) = delete;

  // Adds globals to the protocol's (and its modules') environments, after
  // `bws`; called with the environment on top of the stack. Before start().
  void set_extra_globals(std::function<void(lua_State*)> add);

  // Loads the file (text only, sandboxed). A load failure is not thrown: the
  // runner goes to Error with the message. Throws bws::Error if started twice.
  Status start(const std::string& path);

  // Resumes the main chunk once; `now_s` is the step clock bws.wait.seconds
  // measures. Running until the chunk returns; a chunk that never ends keeps
  // Running (the session's maximum duration stops it).
  Status step(double now_s);

  // Event callbacks (bws.on_cycle / bws.on_safety), each under its own budget.
  // Ignored unless Running.
  void deliver_cycle(const CycleEvent& ev);
  void deliver_safety(const std::string& state, const std::string& cause);

  // What the main chunk waits for, as its bws.wait.* call said when it last
  // yielded: the end of a time wait, or the cycles a cycle wait still needs.
  // None of the protocol's own code runs before (its callbacks still do).
  // `bws check` uses it to give a protocol that waits past the session's
  // maximum duration its verdict without simulating the hours up to it.
  struct Wait {
    double until_s = -std::numeric_limits<double>::infinity();  // bws.wait.seconds: its end; else -inf
    double cycles = 0.0;       // bws.wait.cycles: cycles still to come; else 0
    bool either_side = false;  // ... counted on both legs (side "any")
  };
  const Wait& wait() const { return wait_; }
  // "file:line" of the protocol line that waits ("" when not waiting): the
  // innermost frame of the protocol file itself, else of the module that
  // called the wait.
  std::string wait_site() const;

  Status status() const { return status_; }
  bool healthy() const { return status_ != Status::Error; }
  const std::string& error() const { return error_; }  // "" unless Error
  const std::string& path() const { return path_; }
  LuaSandbox& sandbox() { return *sandbox_; }

 private:
  void fail(const std::string& message);
  void extend_environment(lua_State* L);
  void run_callback(int (*trampoline)(lua_State*), const void* a, const void* b);
  static int cycle_trampoline(lua_State* L);
  static int safety_trampoline(lua_State* L);
  static int step_now(lua_State* L);
  static int on_protocol_coroutine(lua_State* L);

  ScriptHost& host_;
  std::unique_ptr<LuaSandbox> sandbox_;
  std::function<void(lua_State*)> extra_globals_;
  Status status_ = Status::NotStarted;
  std::string error_;
  std::string path_;
  double now_s_ = 0.0;
  Wait wait_;  // see wait()
  lua_State* main_ = nullptr;      // the protocol's coroutine
  lua_State* callback_ = nullptr;  // the coroutine callbacks run on (reused)
  int main_ref_ = -2, callback_ref_ = -2;  // LUA_NOREF
  int prelude_ref_ = -2, dispatch_cycle_ref_ = -2, dispatch_safety_ref_ = -2;
};

const char* to_string(ProtocolRunner::Status s);

}  // namespace bws::lua
