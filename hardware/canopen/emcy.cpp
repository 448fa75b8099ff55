#include "hardware/canopen/emcy.hpp"

#include "hardware/canopen/cob_id.hpp"

#include <cstdio>

namespace bws::canopen {
namespace {

struct CodeText {
  uint16_t code;
  uint16_t mask;  // 0xFFFF exact, 0xFF00 / 0xF000 class
  const char* text;
};

// Most specific first: exact codes, then 0xFF00 sub-classes, then 0xF000 classes.
constexpr CodeText kCodes[] = {
    {0x0000, 0xFFFF, "error reset or no error"},
    {0x2310, 0xFFFF, "continuous over-current"},
    {0x2311, 0xFFFF, "continuous over-current (device internal)"},
    {0x2320, 0xFFFF, "short circuit / earth leakage"},
    {0x3110, 0xFFFF, "mains over-voltage"},
    {0x3120, 0xFFFF, "mains under-voltage"},
    {0x3210, 0xFFFF, "DC-link over-voltage"},
    {0x3220, 0xFFFF, "DC-link under-voltage"},
    {0x4210, 0xFFFF, "device over-temperature"},
    {0x4310, 0xFFFF, "drive over-temperature"},
    {0x5530, 0xFFFF, "data storage (EEPROM) error"},
    {0x7121, 0xFFFF, "motor blocked"},
    {0x7305, 0xFFFF, "incremental sensor 1 fault"},
    {0x8110, 0xFFFF, "CAN overrun (objects lost)"},
    {0x8120, 0xFFFF, "CAN in error passive mode"},
    {0x8130, 0xFFFF, "life guard error or heartbeat error"},
    {0x8140, 0xFFFF, "recovered from bus off"},
    {0x8150, 0xFFFF, "CAN-ID collision"},
    {0x8210, 0xFFFF, "PDO not processed due to length error"},
    {0x8220, 0xFFFF, "PDO length exceeded"},
    {0x8240, 0xFFFF, "unexpected SYNC data length"},
    {0x8250, 0xFFFF, "RPDO timeout"},
    {0x8611, 0xFFFF, "following error"},
    {0x8612, 0xFFFF, "reference limit"},
    {0x2100, 0xFF00, "current, device input side"},
    {0x2200, 0xFF00, "current inside the device"},
    {0x2300, 0xFF00, "current, device output side"},
    {0x3100, 0xFF00, "mains voltage"},
    {0x3200, 0xFF00, "voltage inside the device"},
    {0x3300, 0xFF00, "output voltage"},
    {0x4100, 0xFF00, "ambient temperature"},
    {0x4200, 0xFF00, "device temperature"},
    {0x4300, 0xFF00, "drive temperature"},
    {0x5400, 0xFF00, "power section"},
    {0x6100, 0xFF00, "internal software"},
    {0x6200, 0xFF00, "user software"},
    {0x6300, 0xFF00, "data set"},
    {0x7300, 0xFF00, "sensor"},
    {0x8100, 0xFF00, "communication"},
    {0x8200, 0xFF00, "protocol error"},
    {0x8300, 0xFF00, "torque control"},
    {0x8400, 0xFF00, "velocity speed controller"},
    {0x8500, 0xFF00, "position controller"},
    {0x8600, 0xFF00, "positioning controller"},
    {0xFF00, 0xFF00, "device specific"},
    {0x1000, 0xF000, "generic error"},
    {0x2000, 0xF000, "current"},
    {0x3000, 0xF000, "voltage"},
    {0x4000, 0xF000, "temperature"},
    {0x5000, 0xF000, "device hardware"},
    {0x6000, 0xF000, "device software"},
    {0x7000, 0xF000, "additional modules"},
    {0x8000, 0xF000, "monitoring"},
    {0x9000, 0xF000, "external error"},
    {0xF000, 0xF000, "additional functions"},
};

constexpr const char* kRegisterBits[8] = {"generic", "current", "voltage", "temperature",
                                          "communication", "device profile", "reserved", "manufacturer"};

}  // namespace

bool decode_emcy(const can::Frame& f, Emcy& out) {
  if (f.flags != 0 || f.len != 8) return false;
  const CobInfo info = classify_cob_id(f.id);
  if (info.kind != CobKind::Emcy) return false;
  out.node = info.node;
  out.code = static_cast<uint16_t>(f.data[0] | (f.data[1] << 8));
  out.error_register = f.data[2];
  for (int i = 0; i < 5; ++i) out.manufacturer[i] = f.data[3 + i];
  return true;
}

can::Frame encode_emcy(const Emcy& e) {
  can::Frame f;
  f.id = emcy_cob_id(e.node);
  f.len = 8;
  f.data[0] = static_cast<uint8_t>(e.code & 0xFF);
  f.data[1] = static_cast<uint8_t>(e.code >> 8);
  f.data[2] = e.error_register;
  for (int i = 0; i < 5; ++i) f.data[3 + i] = e.manufacturer[i];
  return f;
}

const char* emcy_code_text(uint16_t code) {
  for (const auto& c : kCodes)
    if ((code & c.mask) == c.code) return c.text;
  return "unknown error code";
}

std::string error_register_text(uint8_t reg) {
  if (reg == 0) return "none";
  std::string s;
  for (int b = 0; b < 8; ++b) {
    if (!(reg & (1u << b))) continue;
    if (!s.empty()) s += ", ";
    s += kRegisterBits[b];
  }
  return s;
}

std::string describe_emcy(const Emcy& e) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "EMCY node %u: 0x%04X %s, register 0x%02X (", e.node, e.code,
                emcy_code_text(e.code), e.error_register);
  std::string s = buf;
  s += error_register_text(e.error_register);
  std::snprintf(buf, sizeof buf, "), mfr %02X %02X %02X %02X %02X", e.manufacturer[0], e.manufacturer[1],
                e.manufacturer[2], e.manufacturer[3], e.manufacturer[4]);
  return s + buf;
}

}  // namespace bws::canopen
