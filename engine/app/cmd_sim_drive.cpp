// bws sim-drive: the simulated lift, treadmill and load cell as a separate
// process on the UDP CAN bridge (docs/sim-drive.md). It hosts the plant and
// its CiA 402 / load-cell nodes and follows the engine process
// (`bws simulate --lift ... --drive udp:BASE`) in lock-step. Runs until
// SIGINT/SIGTERM, or until --sessions sessions have ended.
#include "app/cli.hpp"
#include "app/commands.hpp"
#include "core/device_config.hpp"
#include "core/error.hpp"
#include "hardware/can/bus_spec.hpp"
#include "hardware/simcan/bridge.hpp"
#include "hardware/simcan/drive_host.hpp"
#include "session/supervisor/shutdown.hpp"

#include <cstdio>

namespace bws::app {

int cmd_sim_drive(const std::vector<std::string>& argv) {
  const Args args("sim-drive",
                  "Hosts the simulated plant (lift, harness, body, load cell, belt) and its CANopen nodes\n"
                  "(CiA 402 lift and treadmill drives, load cell) on the UDP CAN bridge, for\n"
                  "`bws simulate --lift ... --drive udp:BASE` in another process. The engine paces it\n"
                  "(lock-step); the walker's pelvis path and the plant truth travel as simulation-only\n"
                  "frames (docs/sim-drive.md).",
                  {
                      {"bus", "udp:BASE[:SLOT[:SLOTS]]", "UDP bus to serve; SLOT defaults to 1 here (the engine's "
                                                         "default is 0)", ""},
                      {"device", "FILE.json", "device config; must be the one the engine uses (default: the "
                                              "reference lift)", ""},
                      {"sessions", "N", "exit after N sessions have ended (0 = run until SIGINT/SIGTERM)", "0"},
                  },
                  {}, argv);
  if (args.print_help_if_requested()) return 0;
  if (!args.has("bus")) throw UsageError("sim-drive: --bus udp:BASE[:SLOT] is required");
  const std::string text = args.str("bus");
  can::BusSpec spec;
  try {
    spec = can::parse_served_bus_spec(text);
  } catch (const Error& e) {
    throw UsageError(std::string("sim-drive: --bus: ") + e.what());
  }
  if (spec.kind != can::BusSpec::Kind::Udp)
    throw UsageError("sim-drive: --bus must be udp:BASE[:SLOT[:SLOTS]], got '" + text + "'");
  const long sessions = args.integer("sessions");
  if (sessions < 0) throw UsageError("sim-drive: --sessions must be >= 0, got " + args.str("sessions"));
  const DeviceConfig device = args.has("device") ? load_device_config(args.str("device")) : DeviceConfig{};
  validate(device);

  supervisor::install_shutdown_handlers();
  const auto bus = can::open_bus(spec);
  simcan::DriveHost host(*bus, device);
  std::printf("sim-drive on %s (device %s); waiting for an engine\n", bus->name().c_str(), device.name.c_str());
  std::fflush(stdout);
  uint64_t errors_reported = 0;
  int started_reported = 0;
  while (!supervisor::shutdown_requested() && (sessions == 0 || host.sessions_ended() < sessions)) {
    if (!host.poll()) simcan::idle_pause();
    if (host.errors() != errors_reported) {
      errors_reported = host.errors();
      std::fprintf(stderr, "bws sim-drive: refused: %s\n", host.last_error().c_str());
    }
    if (host.sessions_started() != started_reported) {
      started_reported = host.sessions_started();
      std::printf("session %d started\n", started_reported);
      std::fflush(stdout);
    }
  }
  std::printf("sim-drive: %d sessions, %llu plant steps, %llu refused frames\n", host.sessions_started(),
              static_cast<unsigned long long>(host.steps()), static_cast<unsigned long long>(host.errors()));
  return 0;
}

}  // namespace bws::app
