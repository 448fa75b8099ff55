// bws_lua_gen --meta OUT --doc OUT: writes the LuaLS annotation file and the
// reference doc from the API table (the committed copies are
// bindings/lua/bws.meta.lua and docs/lua-api.md; a test keeps them equal).

#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>

#include "lua/api.hpp"

namespace {

bool write(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.close();
  if (!out) {
    std::fprintf(stderr, "bws_lua_gen: cannot write %s\n", path.c_str());
    return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  std::string meta, doc;
  for (int i = 1; i < argc; ++i) {
    const bool has_value = i + 1 < argc;
    if (std::strcmp(argv[i], "--meta") == 0 && has_value) {
      meta = argv[++i];
    } else if (std::strcmp(argv[i], "--doc") == 0 && has_value) {
      doc = argv[++i];
    } else {
      std::fprintf(stderr, "bws_lua_gen: unknown or incomplete argument '%s'\nusage: bws_lua_gen --meta OUT --doc OUT\n",
                   argv[i]);
      return 2;
    }
  }
  if (meta.empty() && doc.empty()) {
    std::fprintf(stderr, "usage: bws_lua_gen --meta OUT --doc OUT\n");
    return 2;
  }
  bool ok = true;
  if (!meta.empty()) ok = write(meta, bws::lua::render_meta()) && ok;
  if (!doc.empty()) ok = write(doc, bws::lua::render_doc()) && ok;
  return ok ? 0 : 1;
}
