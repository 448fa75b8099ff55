#pragma once
// SDO abort codes (CiA 301 table 22) and the error an aborted transfer raises.

#include "core/error.hpp"

#include <cstdint>
#include <string>

namespace bws::canopen {

namespace abort_code {
constexpr uint32_t kToggleBit = 0x05030000;
constexpr uint32_t kTimeout = 0x05040000;
constexpr uint32_t kCommandSpecifier = 0x05040001;
constexpr uint32_t kOutOfMemory = 0x05040005;
constexpr uint32_t kUnsupportedAccess = 0x06010000;
constexpr uint32_t kWriteOnly = 0x06010001;
constexpr uint32_t kReadOnly = 0x06010002;
constexpr uint32_t kNoObject = 0x06020000;
constexpr uint32_t kNotMappable = 0x06040041;
constexpr uint32_t kPdoLength = 0x06040042;
constexpr uint32_t kHardware = 0x06060000;
constexpr uint32_t kLengthMismatch = 0x06070010;
constexpr uint32_t kLengthTooHigh = 0x06070012;
constexpr uint32_t kLengthTooLow = 0x06070013;
constexpr uint32_t kNoSubIndex = 0x06090011;
constexpr uint32_t kInvalidValue = 0x06090030;
constexpr uint32_t kValueTooHigh = 0x06090031;
constexpr uint32_t kValueTooLow = 0x06090032;
constexpr uint32_t kGeneral = 0x08000000;
constexpr uint32_t kCannotStore = 0x08000020;
constexpr uint32_t kLocalControl = 0x08000021;
constexpr uint32_t kDeviceState = 0x08000022;
constexpr uint32_t kNoData = 0x08000024;
}  // namespace abort_code

// Lower-case text of a code, e.g. 0x06020000 -> "object does not exist in the
// object dictionary"; "unknown abort code" for codes outside the table.
const char* sdo_abort_text(uint32_t code);
// "0x06020000 object does not exist in the object dictionary".
std::string describe_sdo_abort(uint32_t code);

enum class SdoDirection : uint8_t { Upload, Download };

// An SDO transfer that ended in an abort, sent by the server or by this client
// (toggle error, timeout, size mismatch). what() is e.g.
//   "SDO upload 0x6041:00 from node 1 aborted: 0x06020000 object does not exist in the object dictionary"
class SdoAbortError : public Error {
 public:
  SdoAbortError(SdoDirection direction, uint8_t node, uint16_t index, uint8_t sub, uint32_t code,
                bool by_client, const std::string& detail = "");
  uint32_t code() const { return code_; }
  uint8_t node() const { return node_; }
  uint16_t index() const { return index_; }
  uint8_t sub() const { return sub_; }
  bool by_client() const { return by_client_; }

 private:
  uint32_t code_;
  uint8_t node_;
  uint16_t index_;
  uint8_t sub_;
  bool by_client_;
};

}  // namespace bws::canopen
