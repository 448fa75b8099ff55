#include "hardware/canopen/cia402/drive_objects.hpp"

namespace bws::cia402 {

const char* mode_name(int8_t mode) {
  switch (mode) {
    case 1: return "profile position";
    case 6: return "homing";
    case 8: return "cyclic synchronous position";
    case 9: return "cyclic synchronous velocity";
    default: return "unsupported mode";
  }
}

}  // namespace bws::cia402
