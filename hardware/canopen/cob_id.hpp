#pragma once
// CiA 301 pre-defined connection set: COB-IDs of the CANopen services from
// function code (bits 10..7) and node id (bits 6..0).

#include <cstdint>

namespace bws::canopen {

constexpr uint32_t kNmtCobId = 0x000;
constexpr uint32_t kSyncCobId = 0x080;
constexpr uint32_t kTimeCobId = 0x100;
constexpr uint32_t kEmcyBase = 0x080;
constexpr uint32_t kTpdoBase = 0x180;     // TPDO1; TPDOn = 0x180 + 0x100 (n-1)
constexpr uint32_t kRpdoBase = 0x200;     // RPDO1; RPDOn = 0x200 + 0x100 (n-1)
constexpr uint32_t kSdoResponseBase = 0x580;  // server -> client
constexpr uint32_t kSdoRequestBase = 0x600;   // client -> server
constexpr uint32_t kHeartbeatBase = 0x700;
constexpr uint32_t kLssMasterCobId = 0x7E5, kLssSlaveCobId = 0x7E4;

constexpr bool valid_node_id(int node) { return node >= 1 && node <= 127; }

constexpr uint32_t emcy_cob_id(uint8_t node) { return kEmcyBase + node; }
constexpr uint32_t tpdo_cob_id(int n, uint8_t node) { return kTpdoBase + 0x100u * static_cast<uint32_t>(n - 1) + node; }
constexpr uint32_t rpdo_cob_id(int n, uint8_t node) { return kRpdoBase + 0x100u * static_cast<uint32_t>(n - 1) + node; }
constexpr uint32_t sdo_request_cob_id(uint8_t node) { return kSdoRequestBase + node; }
constexpr uint32_t sdo_response_cob_id(uint8_t node) { return kSdoResponseBase + node; }
constexpr uint32_t heartbeat_cob_id(uint8_t node) { return kHeartbeatBase + node; }

enum class CobKind : uint8_t { Nmt, Sync, Time, Emcy, Tpdo, Rpdo, SdoResponse, SdoRequest, Heartbeat, Lss, Unknown };

struct CobInfo {
  CobKind kind = CobKind::Unknown;
  uint8_t node = 0;        // 0 for broadcast services
  uint8_t pdo_number = 0;  // 1..4 for PDOs
};

// Classifies an 11-bit identifier by the pre-defined connection set.
constexpr CobInfo classify_cob_id(uint32_t id) {
  const uint8_t node = static_cast<uint8_t>(id & 0x7F);
  const uint32_t fc = id & 0x780;
  if (id > 0x7FF) return {};
  if (id == kNmtCobId) return {CobKind::Nmt, 0, 0};
  if (id == kSyncCobId) return {CobKind::Sync, 0, 0};
  if (id == kTimeCobId) return {CobKind::Time, 0, 0};
  if (id == kLssMasterCobId || id == kLssSlaveCobId) return {CobKind::Lss, 0, 0};
  if (node == 0) return {};
  switch (fc) {
    case 0x080: return {CobKind::Emcy, node, 0};
    case 0x180: return {CobKind::Tpdo, node, 1};
    case 0x200: return {CobKind::Rpdo, node, 1};
    case 0x280: return {CobKind::Tpdo, node, 2};
    case 0x300: return {CobKind::Rpdo, node, 2};
    case 0x380: return {CobKind::Tpdo, node, 3};
    case 0x400: return {CobKind::Rpdo, node, 3};
    case 0x480: return {CobKind::Tpdo, node, 4};
    case 0x500: return {CobKind::Rpdo, node, 4};
    case 0x580: return {CobKind::SdoResponse, node, 0};
    case 0x600: return {CobKind::SdoRequest, node, 0};
    case 0x700: return {CobKind::Heartbeat, node, 0};
    default: return {};
  }
}

}  // namespace bws::canopen
