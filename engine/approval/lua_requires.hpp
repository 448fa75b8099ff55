#pragma once
// Static scan of the modules a Lua protocol requires, so an approval can pin
// every byte the protocol will run. Only calls with a string literal count:
//   require "x"   require 'x'   require [[x]]   require("x")
// Anything else that calls the global `require` (a variable, a concatenation,
// a table argument) cannot be pinned and is an error naming file:line.
// Comments and string contents are skipped; `t.require` / `t:require` are
// fields, not the global, and are ignored.
//
// A module name is dotted identifiers ([A-Za-z0-9_]+ joined by '.'), found at
// scripts/lib/<name with '.' as '/'>.lua: `require` reaches only scripts/lib.

#include <filesystem>
#include <string>
#include <vector>

namespace bws::approval {

struct RequireCall {
  std::string module;
  long line = 0;
};

// The literal require calls in one Lua source, in file order. `file` names
// the source in errors ("protocols/a.lua:7: require needs a string literal ...").
std::vector<RequireCall> scan_requires(const std::string& source, const std::string& file);

struct RequiredModule {
  std::string name;
  std::string path;  // relative to the repository root, '/'-separated
};

// Every module reached from `protocol` (relative to `repo_root`), transitively,
// sorted by name. Throws bws::Error "file:line: ..." for a non-literal
// require, a malformed module name or a module file that does not exist.
std::vector<RequiredModule> required_modules(const std::filesystem::path& repo_root, const std::string& protocol);

// scripts/lib/a/b.lua for "a.b"; throws bws::Error for a malformed name.
std::string module_path(const std::string& name);
bool valid_module_name(const std::string& name);

}  // namespace bws::approval
