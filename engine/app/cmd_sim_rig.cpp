// bws sim-rig: a whole simulated rig on a CAN bus, running on the wall clock
// (docs/hardware.md): the lift, treadmill and load-cell nodes in front of the
// simulated plant, and the virtual walker seen by five simulated IMU nodes.
// A `bws run --hw` session on the same bus drives it exactly as it would
// drive the real rig. Runs until SIGINT/SIGTERM or --duration.
#include "app/cli.hpp"
#include "app/commands.hpp"
#include "app/subject_walker.hpp"
#include "core/clock.hpp"
#include "core/device_config.hpp"
#include "core/error.hpp"
#include "core/subject_file.hpp"
#include "core/thread_role.hpp"
#include "hardware/can/bus_spec.hpp"
#include "hardware/simcan/free_rig.hpp"
#include "session/supervisor/shutdown.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <pthread.h>
#include <sched.h>
#include <string>
#include <thread>

namespace bws::app {
namespace {

// Above a real-time engine's control thread (`bws run --hw`: SCHED_FIFO 80):
// the simulated devices stand for hardware with processors of its own, which
// an engine on the same two cores must not be able to delay.
constexpr int kDeviceLoopPriority = 85;

}  // namespace

int cmd_sim_rig(const std::vector<std::string>& argv) {
  const Args args("sim-rig",
                  "A whole simulated rig on a CAN bus, on the wall clock: the CiA 402 lift and treadmill\n"
                  "drives and the load cell in front of the simulated plant, and the virtual walker seen by\n"
                  "five IMU nodes. `bws run --hw DEVICE.json --bus SAME_BUS` drives it as the real rig. The\n"
                  "walker stands until the belt moves, then walks at the belt's speed (docs/hardware.md).",
                  {
                      {"bus", "udp:BASE[:SLOT[:SLOTS]] | socketcan:IFACE",
                       "the bus to serve; a UDP SLOT defaults to 1 here (the engine's default is 0)", ""},
                      {"subject", "SUBJECT.json", "the person the walker stands in for (body, paretic side, Lovett level)", ""},
                      {"device", "FILE.json", "device config; must be the one the engine uses (default: the reference lift)", ""},
                      {"seed", "N", "walker, IMU and plant randomness", "1"},
                      {"duration", "S", "stop after this many seconds (0 = run until SIGINT/SIGTERM)", "0"},
                  },
                  {}, argv);
  if (args.print_help_if_requested()) return 0;
  if (!args.has("bus")) throw UsageError("sim-rig: --bus udp:BASE[:SLOT] or socketcan:IFACE is required");
  if (!args.has("subject")) throw UsageError("sim-rig: --subject SUBJECT.json is required");
  const std::string text = args.str("bus");
  can::BusSpec spec;
  try {
    spec = can::parse_served_bus_spec(text);
  } catch (const Error& e) {
    throw UsageError(std::string("sim-rig: --bus: ") + e.what());
  }
  const double duration_s = args.number_in("duration", 0.0, 7 * 24 * 3600.0);
  const long seed = args.integer("seed");
  if (seed < 0) throw UsageError("sim-rig: --seed must be >= 0, got " + args.str("seed"));

  simcan::FreeRigOptions o;
  o.device = args.has("device") ? load_device_config(args.str("device")) : DeviceConfig{};
  validate(o.device);
  const SubjectFile subject = load_subject_file(args.str("subject"));
  o.walker = walker_for(subject);
  o.seed = static_cast<uint64_t>(seed);

  supervisor::install_shutdown_handlers();
  const auto bus = can::open_bus(spec);
  simcan::FreeRig rig(*bus, o);  // its walker thread starts here, before the loop turns real-time
  // The devices of a real rig never pause; this loop should not either: a
  // late step is a gap in the load cell's readings, which the engine's 20 ms
  // watchdog takes for a fault. Real-time scheduling where the machine allows it.
  const std::string scheduling = enter_real_time(kDeviceLoopPriority).description;
  std::printf("sim-rig on %s: device %s, subject %s; device loop %s; the walker stands until the belt moves\n",
              bus->name().c_str(), o.device.name.c_str(), subject.pseudonym.c_str(), scheduling.c_str());
  std::fflush(stdout);

  // Rig time follows the wall clock in 1 ms steps; after a late wake-up the
  // steps run back to back until rig time has caught up.
  SteadyClock clock;
  const int64_t t0_ns = clock.now_ns();
  const int64_t end_us = static_cast<int64_t>(duration_s * 1e6);
  int64_t t_us = 0;
  bool walking = false;
  // How well the rig kept to the wall clock: a late or long step is a gap in
  // what the devices send (the engine's 20 ms load-cell watchdog sees it).
  int64_t max_late_us = 0, max_step_us = 0, steps_late_5ms = 0;
  // The walker's changes are printed by another thread: a write to the log
  // can block behind the engine's fsync on the same disk, and inside this
  // loop it did: the "walker stands" line once silenced every node for 20 ms
  // (a load-cell hold of the session on the other end).
  std::atomic<int64_t> change_us{-1};
  std::atomic<bool> change_walking{false};
  std::atomic<double> change_belt_mps{0.0};
  std::atomic<bool> loop_done{false};
  std::thread reporter([&] {
    sched_param normal{};
    pthread_setschedparam(pthread_self(), SCHED_OTHER, &normal);  // not the device loop's real-time class
    int64_t printed_us = -1;
    for (;;) {
      const bool done = loop_done.load();
      const int64_t at = change_us.load();
      if (at != printed_us) {
        printed_us = at;
        if (change_walking.load())
          std::printf("%.2f s: the belt moves (%.2f m/s); the walker walks\n", static_cast<double>(at) * 1e-6,
                      change_belt_mps.load());
        else
          std::printf("%.2f s: the belt has stopped; the walker stands\n", static_cast<double>(at) * 1e-6);
        std::fflush(stdout);
      }
      if (done) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  });
  while (!supervisor::shutdown_requested() && (end_us == 0 || t_us < end_us)) {
    t_us += simcan::FreeRig::kStepUs;
    clock.sleep_until(t0_ns + t_us * 1000);
    const int64_t began_ns = clock.now_ns();
    const int64_t late_us = (began_ns - t0_ns) / 1000 - t_us;
    max_late_us = std::max(max_late_us, late_us);
    steps_late_5ms += late_us > 5000;
    rig.step(t_us);
    max_step_us = std::max(max_step_us, (clock.now_ns() - began_ns) / 1000);
    if (rig.walking() != walking) {
      walking = rig.walking();
      change_walking.store(walking);
      change_belt_mps.store(rig.belt_speed_mps());
      change_us.store(t_us);  // last: the reporter prints when it changes
    }
  }
  loop_done.store(true);
  reporter.join();
  std::printf("sim-rig: %.1f s, %llu IMU samples sent, %llu simulation-only frames ignored; steps: longest %.1f ms, "
              "latest start %.1f ms, %lld started more than 5 ms late; walker late %llu times\n",
              static_cast<double>(t_us) * 1e-6, static_cast<unsigned long long>(rig.imu_samples_sent()),
              static_cast<unsigned long long>(rig.sim_frames_ignored()), static_cast<double>(max_step_us) * 1e-3,
              static_cast<double>(max_late_us) * 1e-3, static_cast<long long>(steps_late_5ms),
              static_cast<unsigned long long>(rig.walker_underruns()));
  return 0;
}

}  // namespace bws::app
