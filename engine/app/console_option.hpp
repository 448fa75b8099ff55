#pragma once
// `--console [PATH]` for `bws run` and `bws simulate`: the option parser takes
// values only as "--opt VALUE", so a bare --console (the default socket,
// SESSION_DIR/console.sock) becomes "--console=" here, and "--console X.sock"
// or "--console=PATH" name the socket.

#include <string>
#include <vector>

namespace bws::app {

inline std::vector<std::string> with_console_option(const std::vector<std::string>& argv) {
  std::vector<std::string> out;
  for (size_t i = 0; i < argv.size(); ++i) {
    if (argv[i] != "--console") {
      out.push_back(argv[i]);
      continue;
    }
    const bool socket_next = i + 1 < argv.size() && argv[i + 1].size() > 5 &&
                             argv[i + 1].compare(argv[i + 1].size() - 5, 5, ".sock") == 0;
    out.push_back(socket_next ? "--console=" + argv[++i] : "--console=");
  }
  return out;
}

}  // namespace bws::app
