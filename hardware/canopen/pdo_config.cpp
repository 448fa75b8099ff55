#include "hardware/canopen/pdo_config.hpp"

#include "core/error.hpp"
#include "hardware/canopen/sdo_abort.hpp"

namespace bws::canopen {
namespace {

void check_number(int number) {
  if (number < 1 || number > 512) throw Error("PDO number " + std::to_string(number) + " is outside 1..512");
}

uint32_t u32_le(const std::vector<uint8_t>& v) {
  uint32_t x = 0;
  for (size_t i = 0; i < v.size() && i < 4; ++i) x |= static_cast<uint32_t>(v[i]) << (8 * i);
  return x;
}

}  // namespace

uint16_t pdo_communication_index(PdoKind kind, int number) {
  check_number(number);
  return static_cast<uint16_t>((kind == PdoKind::Rpdo ? 0x1400 : 0x1800) + number - 1);
}

uint16_t pdo_mapping_index(PdoKind kind, int number) {
  check_number(number);
  return static_cast<uint16_t>((kind == PdoKind::Rpdo ? 0x1600 : 0x1A00) + number - 1);
}

std::vector<SdoWrite> pdo_config_sequence(PdoKind kind, int number, uint32_t cob_id, const PdoMapping& mapping,
                                          uint8_t transmission_type) {
  const uint16_t comm = pdo_communication_index(kind, number);
  const uint16_t map = pdo_mapping_index(kind, number);
  if (cob_id == 0 || cob_id > 0x7FF) throw Error("PDO COB-ID " + std::to_string(cob_id) + " is outside 1..0x7FF");
  if (transmission_type > 240)
    throw Error("PDO transmission type " + std::to_string(transmission_type) +
                " is not synchronous (0 acyclic or 1..240 every n-th SYNC)");
  mapping.validate();
  std::vector<SdoWrite> seq;
  seq.push_back({comm, 1, static_cast<int64_t>(cob_id | kPdoInvalidBit), 4});
  seq.push_back({map, 0, 0, 1});
  for (size_t i = 0; i < mapping.entries.size(); ++i)
    seq.push_back({map, static_cast<uint8_t>(i + 1), static_cast<int64_t>(mapping_word(mapping.entries[i])), 4});
  seq.push_back({map, 0, static_cast<int64_t>(mapping.entries.size()), 1});
  seq.push_back({comm, 2, transmission_type, 1});
  seq.push_back({comm, 1, static_cast<int64_t>(cob_id), 4});
  return seq;
}

void configure_pdo(SdoClient& sdo, PdoKind kind, int number, uint32_t cob_id, const PdoMapping& mapping,
                   uint8_t transmission_type) {
  for (const SdoWrite& w : pdo_config_sequence(kind, number, cob_id, mapping, transmission_type))
    sdo.download_integer(w.index, w.sub, w.value, w.size);
}

void add_pdo_objects(ObjectDictionary& od, PdoKind kind, int number, uint32_t default_cob_id) {
  const uint16_t comm = pdo_communication_index(kind, number);
  const uint16_t map = pdo_mapping_index(kind, number);
  od.add(comm, 0, OdType::U8, 2, OdAccess::ReadOnly);
  od.add(comm, 1, OdType::U32, static_cast<int64_t>(default_cob_id | kPdoInvalidBit));
  od.add(comm, 2, OdType::U8, 1);
  od.add(map, 0, OdType::U8, 0);
  for (uint8_t s = 1; s <= 8; ++s) od.add(map, s, OdType::U32, 0);
  ObjectDictionary* d = &od;
  const auto valid = [d, comm] { return (static_cast<uint32_t>(d->get_int(comm, 1)) & kPdoInvalidBit) == 0; };
  od.on_write(comm, 1, [d, comm, valid](uint16_t, uint8_t, const std::vector<uint8_t>& v) -> uint32_t {
    const uint32_t next = u32_le(v), now = static_cast<uint32_t>(d->get_int(comm, 1));
    // CiA 301: the COB-ID bits may only change while the PDO is invalid.
    if (valid() && !(next & kPdoInvalidBit) && (next & 0x7FF) != (now & 0x7FF)) return abort_code::kInvalidValue;
    if ((next & 0x7FF) == 0) return abort_code::kInvalidValue;
    return 0;
  });
  od.on_write(map, -1, [d, map, valid](uint16_t, uint8_t sub, const std::vector<uint8_t>& v) -> uint32_t {
    if (valid()) return abort_code::kDeviceState;
    if (sub == 0) {
      const uint32_t count = u32_le(v);
      if (count > 8) return abort_code::kValueTooHigh;
      unsigned bits = 0;
      for (uint8_t s = 1; s <= count; ++s) bits += static_cast<uint32_t>(d->get_int(map, s)) & 0xFF;
      if (bits > 64) return abort_code::kPdoLength;
      return 0;
    }
    if (d->get_int(map, 0) != 0) return abort_code::kDeviceState;
    const PdoEntry e = entry_from_mapping_word(u32_le(v));
    if (e.bits == 0 || e.bits > 64 || !d->contains(e.index, e.sub)) return abort_code::kNotMappable;
    return 0;
  });
}

PdoMapping pdo_mapping_from_od(const ObjectDictionary& od, PdoKind kind, int number) {
  const uint16_t map = pdo_mapping_index(kind, number);
  PdoMapping m;
  const int64_t count = od.get_int(map, 0);
  for (int64_t s = 1; s <= count; ++s) {
    PdoEntry e = entry_from_mapping_word(static_cast<uint32_t>(od.get_int(map, static_cast<uint8_t>(s))));
    if (od.contains(e.index, e.sub)) e.is_signed = od_type_signed(od.type(e.index, e.sub));
    m.entries.push_back(e);
  }
  return m;
}

uint32_t pdo_cob_id_from_od(const ObjectDictionary& od, PdoKind kind, int number) {
  return static_cast<uint32_t>(od.get_int(pdo_communication_index(kind, number), 1));
}

}  // namespace bws::canopen
