// Test helper for lcm_logger_roundtrip.py: publishes the generated test pattern
// of every bws message type over real LCM (udpm), and writes what it sent as
// "CHANNEL<TAB>csv-row" lines (plus "#CHANNEL<TAB>header" lines) so the Python
// side can compare the decoded log field by field.
//
//   publish_pattern URL COUNT EXPECTED_FILE   publish COUNT rounds of all types
//   publish_pattern URL --warmup              publish one BWS_WARMUP message
#include <lcm/lcm-cpp.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <thread>

#include "bws/channels.hpp"
#include "bws/csv.hpp"
#include "bws/pattern.hpp"

namespace {

template <class Msg>
bool send(lcm::LCM& lcm, std::ofstream& out, int64_t k) {
  Msg m{};
  bws::msgs_pattern::fill(m, k);
  const char* ch = bws::channel_of_v<Msg>;
  if (lcm.publish(ch, &m) != 0) {
    std::fprintf(stderr, "publish_pattern: publish on %s failed\n", ch);
    return false;
  }
  std::string line;
  if (k == 0) {
    line = std::string("#") + ch + "\t";
    bws::csv::Csv<Msg>::header(line);
  }
  line += std::string(ch) + "\t";
  bws::csv::Csv<Msg>::row(line, m);
  out << line;
  // Pacing keeps the receiver's socket buffer from overflowing; it is not a timing check.
  std::this_thread::sleep_for(std::chrono::milliseconds(2));
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s URL COUNT EXPECTED_FILE | URL --warmup\n", argv[0]);
    return 2;
  }
  lcm::LCM lcm(argv[1]);
  if (!lcm.good()) {
    std::fprintf(stderr, "publish_pattern: cannot open LCM at %s\n", argv[1]);
    return 1;
  }
  if (std::strcmp(argv[2], "--warmup") == 0) {
    const char byte = 'w';
    return lcm.publish("BWS_WARMUP", &byte, 1) == 0 ? 0 : 1;
  }
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s URL COUNT EXPECTED_FILE\n", argv[0]);
    return 2;
  }
  const long count = std::strtol(argv[2], nullptr, 10);
  std::ofstream out(argv[3], std::ios::binary);
  if (count <= 0 || !out) {
    std::fprintf(stderr, "publish_pattern: bad COUNT '%s' or cannot write %s\n", argv[2], argv[3]);
    return 2;
  }
  bool ok = true;
  for (int64_t k = 0; k < count && ok; ++k) {
#define BWS_SEND(CH, T) ok = ok && send<bws::T>(lcm, out, k);
    BWS_FOR_EACH_CHANNEL(BWS_SEND)
#undef BWS_SEND
  }
  out.close();
  return ok && out ? 0 : 1;
}
