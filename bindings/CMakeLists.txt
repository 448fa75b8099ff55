# bindings/lua: the embedded Lua 5.4 protocol host arrives with the scripting issue.
