#include "app/protocol_modules.hpp"

#include "approval/approval.hpp"
#include "lua/sandbox.hpp"
#include "core/error.hpp"

namespace bws::app {

std::string protocol_lib_dir(const std::string& protocol) {
  try {
    return (approval::find_repo_root(protocol) / "scripts" / "lib").string();
  } catch (const Error&) {
    return lua::default_lib_dir();  // a protocol outside any repository (a scratch file)
  }
}

}  // namespace bws::app
