# bindings/: script engines. They depend only on engine/core; the session's
# protocol host (engine/session/protocol) is what runs them.
add_subdirectory(lua)
