#include "hardware/canopen/pdo.hpp"

#include "core/error.hpp"
#include "hardware/canopen/object_dictionary.hpp"

#include <cstring>

namespace bws::canopen {
namespace {

uint64_t low_bits_mask(unsigned bits) { return bits >= 64 ? ~uint64_t{0} : (uint64_t{1} << bits) - 1; }

}  // namespace

size_t PdoMapping::total_bits() const {
  size_t n = 0;
  for (const auto& e : entries) n += e.bits;
  return n;
}

void PdoMapping::validate() const {
  if (entries.size() > 8)
    throw Error("PDO mapping: " + std::to_string(entries.size()) + " entries, at most 8 are allowed");
  for (size_t i = 0; i < entries.size(); ++i)
    if (entries[i].bits == 0 || entries[i].bits > 64)
      throw Error("PDO mapping: entry " + std::to_string(i + 1) + " (" + od_address(entries[i].index, entries[i].sub) +
                  ") has " + std::to_string(entries[i].bits) + " bits, expected 1..64");
  if (total_bits() > 64)
    throw Error("PDO mapping: " + std::to_string(total_bits()) + " bits do not fit the 64-bit PDO payload");
}

bool pack_pdo(const PdoMapping& m, const int64_t* values, size_t count, can::Frame& f) {
  if (count != m.entries.size() || m.total_bits() > 64) return false;
  uint64_t payload = 0;
  unsigned pos = 0;
  for (size_t i = 0; i < count; ++i) {
    const unsigned bits = m.entries[i].bits;
    payload |= (static_cast<uint64_t>(values[i]) & low_bits_mask(bits)) << pos;
    pos += bits;
  }
  f.len = static_cast<uint8_t>((pos + 7) / 8);
  for (unsigned b = 0; b < 8; ++b) f.data[b] = b < f.len ? static_cast<uint8_t>(payload >> (8 * b)) : 0;
  return true;
}

bool unpack_pdo(const PdoMapping& m, const can::Frame& f, int64_t* values, size_t count) {
  if (count != m.entries.size() || m.total_bits() > 64 || f.len < m.payload_bytes()) return false;
  uint64_t payload = 0;
  for (unsigned b = 0; b < f.len && b < 8; ++b) payload |= static_cast<uint64_t>(f.data[b]) << (8 * b);
  unsigned pos = 0;
  for (size_t i = 0; i < count; ++i) {
    const unsigned bits = m.entries[i].bits;
    uint64_t v = (pos >= 64 ? 0 : payload >> pos) & low_bits_mask(bits);
    if (m.entries[i].is_signed && bits < 64 && ((v >> (bits - 1)) & 1)) v |= ~low_bits_mask(bits);
    values[i] = static_cast<int64_t>(v);
    pos += bits;
  }
  return true;
}

}  // namespace bws::canopen
