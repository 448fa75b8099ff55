#pragma once
// Where a protocol's `require` finds its modules: the scripts/lib of the
// protocol's own repository (the folder above it holding protocols/ and
// scripts/, the root `bws protocol approve` and `verify` hash), else this
// build's scripts/lib. A study kept in its own repository then runs the
// modules it was approved with, not the ones shipped with the engine.
#include <string>

namespace bws::app {

std::string protocol_lib_dir(const std::string& protocol);

}  // namespace bws::app
