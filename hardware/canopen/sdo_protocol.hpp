#pragma once
// SDO wire format (CiA 301 §7.2.4.3), shared by the client, the server and
// the trace decoder so that the bit layout is written down once.
//
// Byte 0 holds the command specifier (bits 7..5) and per-service bits:
//   client -> server (0x600+node)        server -> client (0x580+node)
//   ccs 1 initiate download  n e s       scs 3 initiate download response
//   ccs 0 download segment   t n c       scs 1 download segment response  t
//   ccs 2 initiate upload                scs 2 initiate upload response   n e s
//   ccs 3 upload segment     t           scs 0 upload segment response    t n c
//   cs  4 abort transfer (both directions; bytes 4..7 = abort code)
// Initiate frames carry index (bytes 1..2, little-endian) and sub-index
// (byte 3); e = expedited, s = size indicated, n = unused bytes, t = toggle,
// c = no more segments.

#include "hardware/can/bus.hpp"

#include <cstdint>

namespace bws::canopen::sdo {

constexpr uint8_t kCcsDownloadSegment = 0, kCcsInitiateDownload = 1, kCcsInitiateUpload = 2, kCcsUploadSegment = 3;
constexpr uint8_t kScsUploadSegment = 0, kScsDownloadSegment = 1, kScsInitiateUpload = 2, kScsInitiateDownload = 3;
constexpr uint8_t kCsAbort = 4;

constexpr uint8_t command_specifier(uint8_t byte0) { return static_cast<uint8_t>(byte0 >> 5); }
constexpr bool toggle_bit(uint8_t byte0) { return (byte0 & 0x10) != 0; }
constexpr bool expedited_bit(uint8_t byte0) { return (byte0 & 0x02) != 0; }
constexpr bool size_bit(uint8_t byte0) { return (byte0 & 0x01) != 0; }
// Bytes used by an expedited initiate (n in bits 3..2); 4 when size is not indicated.
constexpr uint8_t expedited_size(uint8_t byte0) { return size_bit(byte0) ? static_cast<uint8_t>(4 - ((byte0 >> 2) & 3)) : 4; }
// Data bytes of a segment (n in bits 3..1 = unused bytes of 7).
constexpr uint8_t segment_size(uint8_t byte0) { return static_cast<uint8_t>(7 - ((byte0 >> 1) & 7)); }
constexpr bool last_segment(uint8_t byte0) { return (byte0 & 0x01) != 0; }

inline uint16_t index_of(const can::Frame& f) { return static_cast<uint16_t>(f.data[1] | (f.data[2] << 8)); }
inline uint8_t sub_of(const can::Frame& f) { return f.data[3]; }
inline uint32_t u32_at(const uint8_t* p) {
  return static_cast<uint32_t>(p[0]) | (static_cast<uint32_t>(p[1]) << 8) | (static_cast<uint32_t>(p[2]) << 16) |
         (static_cast<uint32_t>(p[3]) << 24);
}
inline void put_u32(uint8_t* p, uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<uint8_t>(v >> (8 * i));
}

// An 8-byte SDO frame with byte 0 and the multiplexer (index, sub) set.
inline can::Frame make_frame(uint32_t cob_id, uint8_t byte0, uint16_t index, uint8_t sub) {
  can::Frame f;
  f.id = cob_id;
  f.len = 8;
  f.data[0] = byte0;
  f.data[1] = static_cast<uint8_t>(index & 0xFF);
  f.data[2] = static_cast<uint8_t>(index >> 8);
  f.data[3] = sub;
  return f;
}

inline can::Frame abort_frame(uint32_t cob_id, uint16_t index, uint8_t sub, uint32_t code) {
  can::Frame f = make_frame(cob_id, kCsAbort << 5, index, sub);
  put_u32(f.data + 4, code);
  return f;
}

// A segment frame (either direction): byte 0 = cs | t | n | c, 7 data bytes.
inline can::Frame segment_frame(uint32_t cob_id, uint8_t cs, bool toggle, const uint8_t* data, uint8_t n, bool last) {
  can::Frame f;
  f.id = cob_id;
  f.len = 8;
  f.data[0] = static_cast<uint8_t>((cs << 5) | (toggle ? 0x10 : 0) | ((7 - n) << 1) | (last ? 1 : 0));
  for (uint8_t i = 0; i < n; ++i) f.data[1 + i] = data[i];
  return f;
}

}  // namespace bws::canopen::sdo
