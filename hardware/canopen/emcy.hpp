#pragma once
// Emergency object (CiA 301 §7.2.7): 8 bytes from COB-ID 0x080 + node:
// error code (u16 LE), error register (object 0x1001), 5 manufacturer bytes.
// Decoding is allocation-free (control thread); the text helpers return
// static strings, describe_emcy() formats and is for logs.

#include "hardware/can/bus.hpp"

#include <cstdint>
#include <string>

namespace bws::canopen {

struct Emcy {
  uint8_t node = 0;
  uint16_t code = 0;
  uint8_t error_register = 0;
  uint8_t manufacturer[5] = {};
};

// True if f is an EMCY frame (COB-ID 0x081..0x0FF, 8 data bytes).
bool decode_emcy(const can::Frame& f, Emcy& out);
can::Frame encode_emcy(const Emcy& e);

// Text of an error code: the exact CiA 301 / CiA 402 entry if known
// (0x2310 "continuous over-current"), otherwise its class
// (0x2399 -> "current, device output side"), "error reset or no error" for 0.
const char* emcy_code_text(uint16_t code);
// Names of the set error-register bits, e.g. "generic, current"; "none" for 0.
std::string error_register_text(uint8_t reg);
// "EMCY node 1: 0x2310 continuous over-current, register 0x03 (generic, current), mfr 00 00 00 00 00"
std::string describe_emcy(const Emcy& e);

}  // namespace bws::canopen
