-- luacheck --std lua54 scripts/
std = "lua54"
-- The protocol API table is provided by the engine; scripts read it, never assign it.
read_globals = { "bws" }
files["scripts/lib/tests"] = { read_globals = { "expect_eq", "expect_near", "expect_error" } }
max_line_length = 120
