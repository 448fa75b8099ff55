// ns per simple binding call (bws.clock.now from Lua), also through the
// session gate a real-time protocol's calls take (GatedHost), and per
// on_cycle callback delivered by the runner, and what a model swap holds the
// gate for. Run: bench_lua.

#include <benchmark/benchmark.h>

#include <lua.hpp>

#include "bindings/fake_host.hpp"
#include "bindings/lua_test_support.hpp"
#include "lua/api.hpp"
#include "lua/sandbox.hpp"
#include "session/protocol/gated_host.hpp"
#include "session/simulation/com_estimator.hpp"

namespace {

constexpr int kCallsPerRun = 1000;

// A Lua loop of kCallsPerRun calls; the loop's own cost is in the figure
// (BM_EmptyLuaLoop gives it alone).
void run_loop(benchmark::State& state, const char* body, bws::lua::ScriptHost& host) {
  bws::lua::LuaSandbox sandbox;
  sandbox.set_environment_extension([&](lua_State* L) {
    bws::lua::push_api(L, &host);
    lua_setfield(L, -2, "bws");
  });
  int fn_ref = LUA_NOREF;
  const std::string code = std::string("local now = bws.clock.now\nreturn function(n)\n  for _ = 1, n do ") + body +
                           " end\nend\n";
  std::string err = sandbox.protect([&](lua_State* L) {
    sandbox.push_environment(L);
    sandbox.load_chunk(L, code.data(), code.size(), "bench.lua");
    lua_call(L, 0, 1);
    fn_ref = luaL_ref(L, LUA_REGISTRYINDEX);
  });
  if (!err.empty()) state.SkipWithError(err.c_str());
  for (auto _ : state) {
    err = sandbox.protect([&](lua_State* L) {
      lua_rawgeti(L, LUA_REGISTRYINDEX, fn_ref);
      lua_pushinteger(L, kCallsPerRun);
      lua_call(L, 1, 0);
    });
    if (!err.empty()) state.SkipWithError(err.c_str());
  }
  state.SetItemsProcessed(state.iterations() * kCallsPerRun);
}

void BM_ClockNowCall(benchmark::State& state) {
  bws::test::FakeHost host;
  run_loop(state, "now()", host);
}
void BM_EmptyLuaLoop(benchmark::State& state) {
  bws::test::FakeHost host;
  run_loop(state, "", host);
}
// The same call from a script on its own thread: an uncontended lock and
// unlock of the (priority-inheritance) session gate around it.
void BM_ClockNowCallThroughTheGate(benchmark::State& state) {
  bws::test::FakeHost host;
  bws::control::SessionGate gate;
  bws::session::GatedHost gated(host, gate);
  run_loop(state, "now()", gated);
}

void BM_OnCycleCallback(benchmark::State& state) {
  bws::test::TempDir dir{"bws-bench-lua"};
  bws::test::FakeHost host;
  bws::lua::ProtocolRunner runner(host);
  runner.start(bws::test::write_file(dir.path() / "cb.lua",
                                     "local n, stance = 0, 0\n"
                                     "bws.on_cycle(function(ev) n = n + 1; stance = stance + ev.stance_pct end)\n"
                                     "while true do bws.wait.seconds(1) end\n"));
  runner.step(0.0);
  bws::lua::CycleEvent ev;
  ev.side = "right";
  ev.stance_pct = 60.0;
  for (auto _ : state) {
    runner.deliver_cycle(ev);
    ++ev.index;
  }
  if (!runner.healthy()) state.SkipWithError(runner.error().c_str());
  state.SetItemsProcessed(state.iterations());
}

void BM_MainChunkStep(benchmark::State& state) {
  bws::test::TempDir dir{"bws-bench-lua"};
  bws::test::FakeHost host;
  bws::lua::ProtocolRunner runner(host);
  runner.start(bws::test::write_file(dir.path() / "step.lua", "while true do bws.wait.seconds(1e9) end\n"));
  double t = 0;
  for (auto _ : state) {
    runner.step(t);
    t += 0.1;
  }
  if (!runner.healthy()) state.SkipWithError(runner.error().c_str());
  state.SetItemsProcessed(state.iterations());
}

// A runaway script: wall time from the step that enters `while true do end`
// to the runner's Error (the instruction budget, 10 M by default). In a
// session the supervisor holds the lift on the next control tick after that
// (test_run_cli checks the tick), so this is the runaway-to-hold time.
void BM_RunawayLoopStopped(benchmark::State& state, const char* body) {
  bws::test::TempDir dir{"bws-bench-lua"};
  const std::string path = bws::test::write_file(dir.path() / "runaway.lua", body);
  for (auto _ : state) {
    state.PauseTiming();
    bws::test::FakeHost host;
    bws::lua::ProtocolRunner runner(host);
    runner.start(path);
    state.ResumeTiming();
    runner.step(0.0);
    if (runner.healthy()) state.SkipWithError("the runaway script was not stopped");
  }
}
BENCHMARK_CAPTURE(BM_RunawayLoopStopped, infinite_loop, "local n = 0\nwhile true do n = n + 1 end\n")
    ->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_RunawayLoopStopped, memory_bomb, "local t = {}\nwhile true do t[#t + 1] = ('x'):rep(1000) .. #t end\n")
    ->Unit(benchmark::kMillisecond)->UseRealTime();

// What a model swap (bws.estimator.swap_model) costs the thread that holds
// the session gate, i.e. how long the control loop waits: the whole swap by
// path (read, checksum, unpack, start the worker), as a batch run and the
// console still do, against only the hand-over of a model the script's
// thread read first (GatedHost with session::prepare_model_file).
void BM_ModelSwapWholeUnderTheGate(benchmark::State& state) {
  bws::session::ComEstimator estimator(BWS_DEFAULT_MODEL, 1.70, 0.53, true);
  for (auto _ : state) estimator.swap_model(std::string(BWS_DEFAULT_MODEL));
}
void BM_ModelSwapHandOverOnly(benchmark::State& state) {
  bws::session::ComEstimator estimator(BWS_DEFAULT_MODEL, 1.70, 0.53, true);
  for (auto _ : state) {
    state.PauseTiming();
    bws::session::StagedModel staged = bws::session::stage_model(BWS_DEFAULT_MODEL);
    state.ResumeTiming();
    estimator.swap_model(std::move(staged));
  }
}
BENCHMARK(BM_ModelSwapWholeUnderTheGate)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ModelSwapHandOverOnly)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK(BM_ClockNowCall);
BENCHMARK(BM_ClockNowCallThroughTheGate);
BENCHMARK(BM_EmptyLuaLoop);
BENCHMARK(BM_OnCycleCallback);
BENCHMARK(BM_MainChunkStep);

}  // namespace

BENCHMARK_MAIN();
