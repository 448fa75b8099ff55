#pragma once
// Kernel receive time stamps for the socket back-ends (UDP, SocketCAN).
//
// Why: a frame's receive time is what the engine's IMU clock alignment and
// the load cell's freshness are measured on. Stamped when the engine reads
// the socket, a frame that waited in the socket buffer while the engine was
// descheduled looks late by the whole wait: 20 ms of engine stall made the
// IMU clock alignment take every buffered sample for a clock jump. The kernel
// stamps each datagram or CAN frame on arrival (SO_TIMESTAMPNS, on
// CLOCK_REALTIME); the back-end converts that into its own clock by the
// frame's age: t = clock.now - (realtime.now - stamp).

#include <cstddef>
#include <cstdint>
#include <sys/types.h>

namespace bws::can {

// Asks the kernel to stamp every received packet on fd. False if refused
// (the back-end then stamps on read, as before).
bool enable_rx_timestamps(int fd);

// recv() of one packet into buf, with its age [ns] since the kernel received
// it (0 when the packet carried no stamp, or the age is negative or over a
// second: the realtime clock was stepped). Returns what recvmsg returns; flags as for recv().
ssize_t receive_stamped(int fd, void* buf, size_t len, int flags, int64_t& age_ns);

}  // namespace bws::can
