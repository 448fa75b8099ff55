#pragma once
// UDP base ports for one test process: derived from the pid so test binaries
// running at the same time do not collide; `block` separates the tests of one
// process. Each block leaves room for a 4-slot bus.
#include <cstdint>
#include <unistd.h>

namespace bws::testing {

inline uint16_t udp_test_port(int block) {
  return static_cast<uint16_t>(20000 + (::getpid() % 2000) * 16 + block * 4);
}

}  // namespace bws::testing
