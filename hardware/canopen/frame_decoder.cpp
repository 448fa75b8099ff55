#include "hardware/canopen/frame_decoder.hpp"

#include "hardware/canopen/cob_id.hpp"
#include "hardware/canopen/emcy.hpp"
#include "hardware/canopen/nmt.hpp"
#include "hardware/canopen/object_dictionary.hpp"
#include "hardware/canopen/sdo_abort.hpp"
#include "hardware/canopen/sdo_protocol.hpp"

#include <linux/can/error.h>

#include <cstdio>

namespace bws::canopen {
namespace {

using namespace sdo;

std::string fmt(const char* format, unsigned a, unsigned b = 0, unsigned c = 0) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, a, b, c);
  return buf;
}

std::string node_str(uint8_t node) { return "node " + std::to_string(node); }

// "2 bytes = 0x0237 (567)" for an expedited payload.
std::string expedited_value(const uint8_t* p, uint8_t n) {
  uint32_t v = 0;
  for (uint8_t i = 0; i < n; ++i) v |= static_cast<uint32_t>(p[i]) << (8 * i);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%u byte%s = 0x%0*X (%u)", n, n == 1 ? "" : "s", 2 * n, v, v);
  return buf;
}

std::string segment_text(const can::Frame& f) {
  const uint8_t n = segment_size(f.data[0]);
  std::string s = std::string("toggle ") + (toggle_bit(f.data[0]) ? "1" : "0") + ", " + std::to_string(n) +
                  (n == 1 ? " byte" : " bytes");
  return last_segment(f.data[0]) ? s + ", last" : s;
}

std::string describe_sdo(const can::Frame& f, bool request, uint8_t node) {
  const std::string who = node_str(node);
  if (f.len != 8)
    return std::string("SDO ") + (request ? "request " : "response ") + who + " malformed (" + std::to_string(f.len) +
           " bytes, expected 8)";
  const uint8_t b0 = f.data[0];
  const uint8_t cs = command_specifier(b0);
  const std::string mux = od_address(index_of(f), sub_of(f));
  if (cs == kCsAbort)
    return std::string("SDO abort ") + (request ? "by client to " : "by ") + who + " " + mux + ": " +
           describe_sdo_abort(u32_at(f.data + 4));
  const auto initiate = [&](const char* what) {
    std::string s = std::string("SDO ") + what + " " + who + " " + mux;
    if (expedited_bit(b0)) return s + " expedited " + expedited_value(f.data + 4, expedited_size(b0));
    if (size_bit(b0)) return s + " segmented, " + std::to_string(u32_at(f.data + 4)) + " bytes";
    return s + " segmented, size not indicated";
  };
  if (request) {
    switch (cs) {
      case kCcsInitiateDownload: return initiate("download request");
      case kCcsDownloadSegment: return "SDO download segment " + who + " " + segment_text(f);
      case kCcsInitiateUpload: return "SDO upload request " + who + " " + mux;
      case kCcsUploadSegment:
        return std::string("SDO upload segment request ") + who + " toggle " + (toggle_bit(b0) ? "1" : "0");
      default: return "SDO block transfer request (ccs " + std::to_string(cs) + ") " + who;
    }
  }
  switch (cs) {
    case kScsInitiateDownload: return "SDO download response " + who + " " + mux + " ok";
    case kScsDownloadSegment:
      return std::string("SDO download segment response ") + who + " toggle " + (toggle_bit(b0) ? "1" : "0");
    case kScsInitiateUpload: return initiate("upload response");
    case kScsUploadSegment: return "SDO upload segment " + who + " " + segment_text(f);
    default: return "SDO block transfer response (scs " + std::to_string(cs) + ") " + who;
  }
}

std::string describe_error_frame(const can::Frame& f) {
  struct Bit {
    uint32_t mask;
    const char* name;
  };
  static constexpr Bit kBits[] = {
      {CAN_ERR_TX_TIMEOUT, "tx timeout"}, {CAN_ERR_LOSTARB, "lost arbitration"},
      {CAN_ERR_CRTL, "controller"},       {CAN_ERR_PROT, "protocol violation"},
      {CAN_ERR_TRX, "transceiver"},       {CAN_ERR_ACK, "no ack"},
      {CAN_ERR_BUSOFF, "bus-off"},        {CAN_ERR_BUSERROR, "bus error"},
      {CAN_ERR_RESTARTED, "restarted"},
  };
  std::string s = "error frame:";
  for (const auto& b : kBits)
    if (f.id & b.mask) s += std::string(" ") + b.name;
  if ((f.id & CAN_ERR_CRTL) && f.len >= 2) {
    const uint8_t c = f.data[1];
    if (c & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) s += " (error passive)";
    else if (c & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) s += " (error warning)";
    if (c & (CAN_ERR_CRTL_RX_OVERFLOW | CAN_ERR_CRTL_TX_OVERFLOW)) s += " (buffer overflow)";
  }
  return s;
}

}  // namespace

std::string describe_frame(const can::Frame& f) {
  if (f.flags & can::Frame::kError) return describe_error_frame(f);
  if (f.flags & can::Frame::kExtended) return fmt("extended id 0x%08X (not CANopen)", f.id);
  const CobInfo info = classify_cob_id(f.id);
  const bool rtr = (f.flags & can::Frame::kRemote) != 0;
  switch (info.kind) {
    case CobKind::Nmt: {
      if (f.len != 2) return "NMT malformed (" + std::to_string(f.len) + " bytes, expected 2)";
      const char* cmd = nmt_command_name(f.data[0]);
      const std::string target = f.data[1] == 0 ? "all nodes" : node_str(f.data[1]);
      return cmd ? std::string("NMT ") + cmd + " -> " + target : fmt("NMT unknown command 0x%02X -> ", f.data[0]) + target;
    }
    case CobKind::Sync:
      return f.len == 0 ? "SYNC" : f.len == 1 ? "SYNC counter " + std::to_string(f.data[0])
                                              : "SYNC malformed (" + std::to_string(f.len) + " bytes)";
    case CobKind::Time: return "TIME stamp";
    case CobKind::Emcy: {
      Emcy e;
      if (decode_emcy(f, e)) return describe_emcy(e);
      return "EMCY " + node_str(info.node) + " malformed (" + std::to_string(f.len) + " bytes, expected 8)";
    }
    case CobKind::Tpdo:
    case CobKind::Rpdo: {
      const std::string name = std::string(info.kind == CobKind::Tpdo ? "TPDO" : "RPDO") +
                               std::to_string(info.pdo_number) + " " + node_str(info.node);
      return rtr ? "remote request " + name : name + " (" + std::to_string(f.len) + " bytes)";
    }
    case CobKind::SdoRequest: return describe_sdo(f, true, info.node);
    case CobKind::SdoResponse: return describe_sdo(f, false, info.node);
    case CobKind::Heartbeat: {
      if (rtr) return "node guarding request " + node_str(info.node);
      if (f.len != 1) return "heartbeat " + node_str(info.node) + " malformed (" + std::to_string(f.len) + " bytes)";
      if ((f.data[0] & 0x7F) == 0) return "boot-up " + node_str(info.node);
      const char* st = nmt_state_name(f.data[0]);
      return "heartbeat " + node_str(info.node) + ": " + (st ? st : fmt("unknown state 0x%02X", f.data[0]));
    }
    case CobKind::Lss: return f.id == kLssMasterCobId ? "LSS master request" : "LSS slave response";
    case CobKind::Unknown: break;
  }
  return fmt("unknown COB-ID 0x%03X", f.id);
}

std::string trace_line(const can::Frame& f) {
  char head[64];
  const bool ext = (f.flags & (can::Frame::kExtended | can::Frame::kError)) != 0;
  std::snprintf(head, sizeof head, "%12.6f  %*s%0*X  [%u]  ", static_cast<double>(f.t_us) * 1e-6, ext ? 0 : 5, "",
                ext ? 8 : 3, f.id, f.len);
  std::string s = head;
  char byte[4];
  for (unsigned i = 0; i < 8; ++i) {
    if (i < f.len && !(f.flags & can::Frame::kRemote)) {
      std::snprintf(byte, sizeof byte, "%02X ", f.data[i]);
      s += byte;
    } else {
      s += "   ";
    }
  }
  return s + " " + describe_frame(f);
}

}  // namespace bws::canopen
