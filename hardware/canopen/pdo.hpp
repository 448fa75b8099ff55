#pragma once
// Process data objects (CiA 301 §7.2.2): a mapping (which objects, in which
// order, how many bits each) and the packing of mapped values into the up to
// 8-byte PDO payload, little-endian, bit-packed in mapping order (the first
// entry starts at bit 0 of byte 0).
//
// pack_pdo / unpack_pdo run on the control thread: no allocation, no
// exceptions; a mapping is validated once, when it is built.

#include "hardware/can/bus.hpp"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace bws::canopen {

struct PdoEntry {
  uint16_t index = 0;
  uint8_t sub = 0;
  uint8_t bits = 0;        // 1..64
  bool is_signed = false;  // not on the wire: how unpack extends the value
};

// The 32-bit mapping word of object 0x1600/0x1A00 sub n: index << 16 | sub << 8 | bits.
constexpr uint32_t mapping_word(const PdoEntry& e) {
  return (static_cast<uint32_t>(e.index) << 16) | (static_cast<uint32_t>(e.sub) << 8) | e.bits;
}
constexpr PdoEntry entry_from_mapping_word(uint32_t w) {
  return PdoEntry{static_cast<uint16_t>(w >> 16), static_cast<uint8_t>((w >> 8) & 0xFF),
                  static_cast<uint8_t>(w & 0xFF), false};
}

struct PdoMapping {
  std::vector<PdoEntry> entries;  // at most 8 (sub-indices 1..8 of the mapping object)

  size_t total_bits() const;
  size_t payload_bytes() const { return (total_bits() + 7) / 8; }
  // Throws bws::Error naming the entry (position and index:sub) when an entry
  // has 0 or > 64 bits, there are more than 8 entries or more than 64 bits.
  void validate() const;
};

// Packs values[i] (for entries[i]; count must equal entries.size()) into f.data
// and sets f.len. Values are truncated to their bit width. Returns false if
// count does not match.
bool pack_pdo(const PdoMapping& m, const int64_t* values, size_t count, can::Frame& f);
// Unpacks f's payload into values[0..count). Returns false if the frame is
// shorter than the mapping (CiA 301: such a PDO is not processed, EMCY 0x8210)
// or count does not match.
bool unpack_pdo(const PdoMapping& m, const can::Frame& f, int64_t* values, size_t count);

}  // namespace bws::canopen
