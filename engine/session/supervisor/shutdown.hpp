#pragma once
// SIGINT / SIGTERM during a session: the handler only sets an async-signal-safe
// flag. The loop polls shutdown_requested() every tick and treats it as an
// operator pause (-> hold: the lift decelerates and holds, the treadmill ramps
// down), then ends the session cleanly once the lift is held. A signal never
// kills the process mid-motion.

namespace bws::supervisor {

// Installs the handlers (idempotent; call off the control thread, at session start).
// Throws bws::Error if sigaction fails.
void install_shutdown_handlers();
// Async-signal-safe read of the flag; true after SIGINT or SIGTERM.
bool shutdown_requested();
// Clears the flag (tests, or a new session in the same process).
void clear_shutdown_request();

}  // namespace bws::supervisor
