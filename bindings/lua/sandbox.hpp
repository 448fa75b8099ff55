#pragma once
// The Lua 5.4 sandbox every protocol and library module runs in (DESIGN.md §7).
//
// One LuaSandbox owns one lua_State made with lua_newstate and a capped
// allocator. Scripts never see the state's globals: each chunk gets its own
// environment table built from an allowlist of the standard library (no os, io,
// debug, package, dofile, loadfile, string.dump; load is text-only; math.random
// is seeded from the session seed). An instruction-count hook gives every
// resume a budget; library loops in C (string patterns, table.insert/remove/
// move/sort) are charged to it (budgeted_library.c), and a CPU-time limit
// per resume backs both. `require` reaches only the configured lib dir.
//
// Errors never escape as Lua panics: every entry into Lua from C++ goes
// through a protected call, and failures come back as "file:line: message".

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

struct lua_State;

namespace bws::lua {

// Called with (module name, resolved path, file bytes) before a required module
// runs; throws (any std::exception) to refuse it. Clinic mode checks hashes here.
using ModuleVerifier =
    std::function<void(const std::string& module, const std::string& path, const std::string& bytes)>;

// <repo>/scripts/lib, fixed at build time.
std::string default_lib_dir();

struct SandboxOptions {
  std::size_t memory_limit_bytes = std::size_t{64} << 20;
  // Per resume / callback. 4 M instructions stop `while true do end` in ~21 ms
  // of wall time on the reference machine (bench_lua BM_RunawayLoopStopped;
  // the target is a runaway in hold within 50 ms); a protocol step uses a few
  // thousand.
  std::uint64_t instruction_budget = 4'000'000;
  // What a user may set it to (`--script-budget`, a manifest's protocol.instruction_budget).
  static constexpr double kMinInstructionBudget = 1e4, kMaxInstructionBudget = 1e15;
  // CPU time per resume / callback (the running thread's), checked with the
  // budget: a backstop for instructions that each do much C work on big
  // strings (`s1 == s2` on 30 MB strings, string.rep in a loop), which the
  // count cannot weigh. A step normally takes well under 50 ms; only a script
  // that would otherwise run for hours reaches this.
  double cpu_time_limit_s = 5.0;
  std::string lib_dir = default_lib_dir();
  std::uint64_t seed = 0;                         // math.random's seed (the session seed)
  std::function<void(const std::string&)> print;  // where print() goes (host log); empty = dropped
  ModuleVerifier verifier;                        // optional
};

// While one is alive, the allocator lets the binding that made it go up to
// kBindingReserveBytes past the memory cap. A binding holds C++ objects
// (strings, vectors from the host) while it builds its Lua result; a memory
// error there unwinds by longjmp past their destructors, and under pcall a
// script could repeat that to leak the engine's own heap without limit. The
// script meets the cap again at its next allocation. Make it outside the
// scope of those objects and end it before raising a Lua error (a reserve a
// longjmp skipped ends at the next resume).
class BindingAllocation {
 public:
  static constexpr std::size_t kBindingReserveBytes = std::size_t{1} << 20;
  explicit BindingAllocation(lua_State* L);
  ~BindingAllocation();
  BindingAllocation(const BindingAllocation&) = delete;
  BindingAllocation& operator=(const BindingAllocation&) = delete;

 private:
  lua_State* L_;
};

class LuaSandbox {
 public:
  explicit LuaSandbox(SandboxOptions options = {});
  ~LuaSandbox();
  LuaSandbox(const LuaSandbox&) = delete;
  LuaSandbox& operator=(const LuaSandbox&) = delete;

  lua_State* state() const { return L_; }
  const SandboxOptions& options() const { return options_; }

  // Adds globals to every environment made from now on (scripts and modules);
  // called with the new environment table on top of the stack, in protected mode.
  void set_environment_extension(std::function<void(lua_State*)> extension);

  // [-0, +1] Pushes a fresh environment (allowlist + extension). Raises Lua
  // errors (memory), so call it from protected code.
  void push_environment(lua_State* L);

  // [-0, +1] Loads text as a chunk named "@<name>", with the environment on
  // top of the stack as its _ENV (the environment is popped and the function
  // pushed). Refuses bytecode. Raises a Lua error "name:line: ..." on failure.
  void load_chunk(lua_State* L, const char* bytes, std::size_t size, const char* name);

  // Reads a script file as bytes; throws bws::Error naming the file.
  static std::string read_file(const std::string& path);

  // Runs `body` in protected mode on the main thread. Returns "" on success or
  // the error message ("file:line: message", memory and budget errors spelled out).
  std::string protect(const std::function<void(lua_State*)>& body);

  // Resumes `co` with nargs arguments on its stack under a fresh instruction
  // budget. Returns lua_resume's status; on error `error` is the formatted
  // message (the coroutine's stack is walked for the line when the message
  // has none), and `nresults` the number of values yielded/returned.
  int resume(lua_State* co, int nargs, int* nresults, std::string* error);

  // Budget and memory accounting.
  void reset_budget();
  std::uint64_t instructions_used() const;
  std::size_t memory_used() const;

  // Formats the error value on top of `thread` (after a failed call or resume
  // on it) into "file:line: message", naming memory and budget failures.
  std::string format_error(lua_State* thread, int status, const std::string& fallback_where);

  struct Impl;  // allocator and hook state (public for the C callbacks)

 private:
  void build_base_library();

  SandboxOptions options_;
  std::unique_ptr<Impl> impl_;
  lua_State* L_ = nullptr;
};

}  // namespace bws::lua
