#pragma once
// A small CANopen object dictionary for simulated nodes: (index, sub) ->
// typed value with an access right and an optional write hook. The SDO server
// (sdo_server.hpp) answers from it; the simulated device reads and updates
// values through get/set.
//
// Values are stored as little-endian bytes, the SDO wire form. Integer
// objects have a fixed size (1, 2 or 4 bytes, or 8 for 64-bit) and refuse a
// write of any other length (abort 0x06070010); byte-string objects
// (VISIBLE_STRING, OCTET_STRING, DOMAIN) take any length up to max_bytes.

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace bws::canopen {

enum class OdType : uint8_t { U8, U16, U32, U64, I8, I16, I32, I64, Bytes };
enum class OdAccess : uint8_t { ReadWrite, ReadOnly, WriteOnly };

size_t od_type_size(OdType t);  // bytes; 0 for Bytes
bool od_type_signed(OdType t);
const char* od_type_name(OdType t);

// Called before a write is stored; returns 0 to accept, or an SDO abort code
// (e.g. 0x08000022 device state, 0x06090031 value too high) to refuse it.
using OdWriteHook = std::function<uint32_t(uint16_t index, uint8_t sub, const std::vector<uint8_t>& value)>;

class ObjectDictionary {
 public:
  // Adds an integer object. Throws bws::Error if it already exists or the value
  // does not fit the type.
  void add(uint16_t index, uint8_t sub, OdType type, int64_t value, OdAccess access = OdAccess::ReadWrite);
  // Adds a byte-string object (text or raw bytes).
  void add_bytes(uint16_t index, uint8_t sub, const std::string& value, OdAccess access = OdAccess::ReadWrite,
                 size_t max_bytes = 256);
  // Hook for one object, or for every sub-index of `index` when sub < 0.
  void on_write(uint16_t index, int sub, OdWriteHook hook);

  bool has_index(uint16_t index) const;
  bool contains(uint16_t index, uint8_t sub) const;

  // SDO access: return 0 or the abort code (no object / sub-index, access,
  // length, or the hook's refusal).
  uint32_t read(uint16_t index, uint8_t sub, std::vector<uint8_t>& out) const;
  uint32_t write(uint16_t index, uint8_t sub, const std::vector<uint8_t>& value);

  // Device-side access (no access check, no hook). Throw bws::Error naming
  // index:sub if the object is missing or of the wrong kind.
  int64_t get_int(uint16_t index, uint8_t sub) const;
  void set_int(uint16_t index, uint8_t sub, int64_t value);
  std::string get_bytes(uint16_t index, uint8_t sub) const;
  OdType type(uint16_t index, uint8_t sub) const;

 private:
  struct Entry {
    OdType type;
    OdAccess access;
    size_t max_bytes;
    std::vector<uint8_t> value;
    OdWriteHook hook;
  };
  static uint32_t key(uint16_t index, uint8_t sub) { return (static_cast<uint32_t>(index) << 8) | sub; }
  const Entry& entry(uint16_t index, uint8_t sub) const;
  std::map<uint32_t, Entry> entries_;
  std::map<uint16_t, OdWriteHook> index_hooks_;
};

// "0x6041:00", the multiplexer as traces and messages print it.
std::string od_address(uint16_t index, uint8_t sub);

}  // namespace bws::canopen
