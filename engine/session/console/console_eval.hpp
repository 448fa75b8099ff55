#pragma once
// ConsoleEvaluator: one console line evaluated like the Lua REPL (docs/console.md),
// in a sandbox made with the session's sandbox options (the same allowlist,
// instruction budget per command and memory cap as a protocol) and a console
// environment that keeps its globals between commands and holds the same `bws`
// API as a protocol, bound to the given host. bws.wait.* and bws.on_* raise an
// error there: a console command runs at once, it cannot wait.
//
// "= expr" and a bare expression return their values; a statement returns
// nothing. Values are shown like the REPL (tab-separated; tables one level
// deep, keys sorted). print() output comes first in the reply. Errors are
// "console:LINE: message"; an unfinished chunk (a `do` without `end`) is
// reported Incomplete so the client can send more.

#include "lua/sandbox.hpp"
#include "lua/script_host.hpp"

#include <memory>
#include <string>

namespace bws::console {

class ConsoleEvaluator {
 public:
  // options.print is replaced (print goes into the reply).
  ConsoleEvaluator(lua::ScriptHost& host, lua::SandboxOptions options);
  ~ConsoleEvaluator();

  struct Result {
    enum class Status { Ok, Error, Incomplete };
    Status status = Status::Ok;
    std::string text;
  };
  Result eval(const std::string& chunk);

  lua::LuaSandbox& sandbox() { return *sandbox_; }

 private:
  std::unique_ptr<lua::LuaSandbox> sandbox_;
  std::string printed_;
  int eval_ref_ = -2;  // LUA_NOREF
};

}  // namespace bws::console
