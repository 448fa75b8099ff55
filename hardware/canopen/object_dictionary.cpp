#include "hardware/canopen/object_dictionary.hpp"

#include "core/error.hpp"
#include "hardware/canopen/sdo_abort.hpp"

#include <cstdio>

namespace bws::canopen {
namespace {

bool fits(OdType t, int64_t v) {
  const size_t n = od_type_size(t);
  if (n == 8) return t == OdType::I64 || v >= 0;
  const int64_t bits = static_cast<int64_t>(8 * n);
  if (od_type_signed(t)) return v >= -(int64_t{1} << (bits - 1)) && v < (int64_t{1} << (bits - 1));
  return v >= 0 && v < (int64_t{1} << bits);
}

std::vector<uint8_t> to_bytes(int64_t v, size_t n) {
  std::vector<uint8_t> b(n);
  for (size_t i = 0; i < n; ++i) b[i] = static_cast<uint8_t>(static_cast<uint64_t>(v) >> (8 * i));
  return b;
}

int64_t from_bytes(const std::vector<uint8_t>& b, bool sign) {
  uint64_t u = 0;
  for (size_t i = 0; i < b.size(); ++i) u |= static_cast<uint64_t>(b[i]) << (8 * i);
  if (sign && b.size() < 8 && (u >> (8 * b.size() - 1)) & 1) u |= ~uint64_t{0} << (8 * b.size());
  return static_cast<int64_t>(u);
}

}  // namespace

bool od_type_signed(OdType t) {
  return t == OdType::I8 || t == OdType::I16 || t == OdType::I32 || t == OdType::I64;
}

std::string od_address(uint16_t index, uint8_t sub) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%04X:%02X", index, sub);
  return buf;
}

size_t od_type_size(OdType t) {
  switch (t) {
    case OdType::U8: case OdType::I8: return 1;
    case OdType::U16: case OdType::I16: return 2;
    case OdType::U32: case OdType::I32: return 4;
    case OdType::U64: case OdType::I64: return 8;
    case OdType::Bytes: return 0;
  }
  return 0;
}

const char* od_type_name(OdType t) {
  switch (t) {
    case OdType::U8: return "UNSIGNED8";
    case OdType::U16: return "UNSIGNED16";
    case OdType::U32: return "UNSIGNED32";
    case OdType::U64: return "UNSIGNED64";
    case OdType::I8: return "INTEGER8";
    case OdType::I16: return "INTEGER16";
    case OdType::I32: return "INTEGER32";
    case OdType::I64: return "INTEGER64";
    case OdType::Bytes: return "OCTET_STRING";
  }
  return "?";
}

void ObjectDictionary::add(uint16_t index, uint8_t sub, OdType type, int64_t value, OdAccess access) {
  if (type == OdType::Bytes) throw Error("object dictionary: " + od_address(index, sub) + ": use add_bytes for byte strings");
  if (entries_.count(key(index, sub))) throw Error("object dictionary: " + od_address(index, sub) + " already exists");
  if (!fits(type, value))
    throw Error("object dictionary: " + od_address(index, sub) + ": value " + std::to_string(value) +
                " does not fit " + od_type_name(type));
  entries_[key(index, sub)] = Entry{type, access, od_type_size(type), to_bytes(value, od_type_size(type)), {}};
}

void ObjectDictionary::add_bytes(uint16_t index, uint8_t sub, const std::string& value, OdAccess access,
                                 size_t max_bytes) {
  if (entries_.count(key(index, sub))) throw Error("object dictionary: " + od_address(index, sub) + " already exists");
  if (value.size() > max_bytes)
    throw Error("object dictionary: " + od_address(index, sub) + ": initial value of " +
                std::to_string(value.size()) + " bytes exceeds max_bytes " + std::to_string(max_bytes));
  entries_[key(index, sub)] = Entry{OdType::Bytes, access, max_bytes, std::vector<uint8_t>(value.begin(), value.end()), {}};
}

void ObjectDictionary::on_write(uint16_t index, int sub, OdWriteHook hook) {
  if (sub < 0) {
    if (!has_index(index)) throw Error("object dictionary: no object " + od_address(index, 0).substr(0, 6) + " to hook");
    index_hooks_[index] = std::move(hook);
    return;
  }
  auto it = entries_.find(key(index, static_cast<uint8_t>(sub)));
  if (it == entries_.end())
    throw Error("object dictionary: no object " + od_address(index, static_cast<uint8_t>(sub)) + " to hook");
  it->second.hook = std::move(hook);
}

bool ObjectDictionary::has_index(uint16_t index) const {
  auto it = entries_.lower_bound(key(index, 0));
  return it != entries_.end() && (it->first >> 8) == index;
}

bool ObjectDictionary::contains(uint16_t index, uint8_t sub) const { return entries_.count(key(index, sub)) != 0; }

uint32_t ObjectDictionary::read(uint16_t index, uint8_t sub, std::vector<uint8_t>& out) const {
  auto it = entries_.find(key(index, sub));
  if (it == entries_.end()) return has_index(index) ? abort_code::kNoSubIndex : abort_code::kNoObject;
  if (it->second.access == OdAccess::WriteOnly) return abort_code::kWriteOnly;
  out = it->second.value;
  return 0;
}

uint32_t ObjectDictionary::write(uint16_t index, uint8_t sub, const std::vector<uint8_t>& value) {
  auto it = entries_.find(key(index, sub));
  if (it == entries_.end()) return has_index(index) ? abort_code::kNoSubIndex : abort_code::kNoObject;
  Entry& e = it->second;
  if (e.access == OdAccess::ReadOnly) return abort_code::kReadOnly;
  if (e.type == OdType::Bytes) {
    if (value.size() > e.max_bytes) return abort_code::kLengthTooHigh;
  } else if (value.size() != od_type_size(e.type)) {
    return abort_code::kLengthMismatch;
  }
  if (e.hook) {
    if (const uint32_t code = e.hook(index, sub, value)) return code;
  }
  auto ih = index_hooks_.find(index);
  if (ih != index_hooks_.end()) {
    if (const uint32_t code = ih->second(index, sub, value)) return code;
  }
  e.value = value;
  return 0;
}

const ObjectDictionary::Entry& ObjectDictionary::entry(uint16_t index, uint8_t sub) const {
  auto it = entries_.find(key(index, sub));
  if (it == entries_.end()) throw Error("object dictionary: no object " + od_address(index, sub));
  return it->second;
}

int64_t ObjectDictionary::get_int(uint16_t index, uint8_t sub) const {
  const Entry& e = entry(index, sub);
  if (e.type == OdType::Bytes) throw Error("object dictionary: " + od_address(index, sub) + " is a byte string, not an integer");
  return from_bytes(e.value, od_type_signed(e.type));
}

void ObjectDictionary::set_int(uint16_t index, uint8_t sub, int64_t value) {
  auto it = entries_.find(key(index, sub));
  if (it == entries_.end()) throw Error("object dictionary: no object " + od_address(index, sub));
  Entry& e = it->second;
  if (e.type == OdType::Bytes) throw Error("object dictionary: " + od_address(index, sub) + " is a byte string, not an integer");
  if (!fits(e.type, value))
    throw Error("object dictionary: " + od_address(index, sub) + ": value " + std::to_string(value) +
                " does not fit " + od_type_name(e.type));
  e.value = to_bytes(value, od_type_size(e.type));
}

std::string ObjectDictionary::get_bytes(uint16_t index, uint8_t sub) const {
  const Entry& e = entry(index, sub);
  return std::string(e.value.begin(), e.value.end());
}

OdType ObjectDictionary::type(uint16_t index, uint8_t sub) const { return entry(index, sub).type; }

}  // namespace bws::canopen
