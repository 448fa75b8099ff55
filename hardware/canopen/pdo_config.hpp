#pragma once
// PDO configuration over SDO (CiA 301 §7.5.2.35-38): the master side writes a
// node's communication object (0x1400+n-1 RPDO, 0x1800+n-1 TPDO) and mapping
// object (0x1600+n-1, 0x1A00+n-1) in the order the standard requires:
//   1. comm:01 COB-ID with bit 31 set        (PDO invalid: mapping may change)
//   2. map:00 = 0                            (clear the mapping)
//   3. map:01..k = mapping words             (index << 16 | sub << 8 | bits)
//   4. map:00 = k                            (activate the mapping)
//   5. comm:02 = transmission type            (0..240: synchronous)
//   6. comm:01 COB-ID with bit 31 clear      (PDO valid)
// The node side (add_pdo_objects) creates those objects in an
// ObjectDictionary and enforces the same rules, so a simulated node refuses a
// sequence in the wrong order as a real one does.

#include "hardware/canopen/object_dictionary.hpp"
#include "hardware/canopen/pdo.hpp"
#include "hardware/canopen/sdo_client.hpp"

#include <cstdint>
#include <vector>

namespace bws::canopen {

enum class PdoKind : uint8_t { Rpdo, Tpdo };  // as seen from the node: RPDO = node receives

constexpr uint32_t kPdoInvalidBit = 0x80000000u;
uint16_t pdo_communication_index(PdoKind kind, int number);  // 0x1400 / 0x1800 + number-1
uint16_t pdo_mapping_index(PdoKind kind, int number);        // 0x1600 / 0x1A00 + number-1

struct SdoWrite {
  uint16_t index;
  uint8_t sub;
  int64_t value;
  uint8_t size;  // bytes
};

// The writes above, in order. Throws bws::Error for number outside 1..512, a
// COB-ID above 0x7FF, a non-synchronous transmission type (> 240) or an
// invalid mapping.
std::vector<SdoWrite> pdo_config_sequence(PdoKind kind, int number, uint32_t cob_id, const PdoMapping& mapping,
                                          uint8_t transmission_type = 1);
// Runs the sequence through a (blocking) SDO client; SdoAbortError propagates.
void configure_pdo(SdoClient& sdo, PdoKind kind, int number, uint32_t cob_id, const PdoMapping& mapping,
                   uint8_t transmission_type = 1);

// Node side: adds comm (sub 0 = 2, 1 = COB-ID, 2 = transmission type) and
// mapping (sub 0..8) objects for one PDO, initially invalid with an empty
// mapping. The write hooks refuse (with the abort code): a COB-ID change while
// the PDO is valid (0x06090030); mapping changes while it is valid
// (0x08000022); entry writes while map:00 != 0 (0x08000022); an entry naming an
// object the dictionary lacks (0x06040041); map:00 > 8 (0x06090031) or a
// mapping over 64 bits (0x06040042). `od` must outlive its hooks.
void add_pdo_objects(ObjectDictionary& od, PdoKind kind, int number, uint32_t default_cob_id);
// The active mapping as configured in `od` (signedness from the mapped
// objects' types), and its COB-ID word (bit 31 = invalid).
PdoMapping pdo_mapping_from_od(const ObjectDictionary& od, PdoKind kind, int number);
uint32_t pdo_cob_id_from_od(const ObjectDictionary& od, PdoKind kind, int number);

}  // namespace bws::canopen
