#include "hardware/canopen/sdo_client.hpp"

#include "core/error.hpp"
#include "hardware/canopen/cob_id.hpp"
#include "hardware/canopen/object_dictionary.hpp"
#include "hardware/canopen/sdo_protocol.hpp"

#include <algorithm>

namespace bws::canopen {

using namespace sdo;

SdoClient::SdoClient(can::Bus& bus, Clock& clock, uint8_t node, SdoClientOptions options)
    : bus_(bus), clock_(clock), node_(node), options_(std::move(options)) {
  if (!valid_node_id(node)) throw Error("SDO client: node id " + std::to_string(node) + " is outside 1..127");
  if (options_.timeout_us <= 0 || options_.poll_interval_us <= 0)
    throw Error("SDO client: timeout_us and poll_interval_us must be > 0");
}

void SdoClient::fail(SdoDirection dir, uint16_t index, uint8_t sub, uint32_t code, const std::string& detail) {
  // Tell the server the transfer is over before raising (best effort).
  bus_.send(abort_frame(sdo_request_cob_id(node_), index, sub, code));
  throw SdoAbortError(dir, node_, index, sub, code, true, detail);
}

void SdoClient::send(const can::Frame& f, SdoDirection dir, uint16_t index, uint8_t sub) {
  if (!bus_.send(f))
    throw Error(std::string("SDO ") + (dir == SdoDirection::Upload ? "upload " : "download ") +
                od_address(index, sub) + " node " + std::to_string(node_) + ": bus " + bus_.name() +
                " refused the request (" + can::bus_state_name(bus_.state()) + ")");
}

can::Frame SdoClient::await_response(SdoDirection dir, uint16_t index, uint8_t sub) {
  const int64_t deadline_ns = clock_.now_ns() + options_.timeout_us * 1000;
  can::Frame f;
  for (;;) {
    while (bus_.receive(f)) {
      if (f.id == sdo_response_cob_id(node_) && f.len == 8 && !(f.flags & can::Frame::kExtended)) {
        // An initiate response or an abort names its object: one for another
        // object answers an earlier request (one that timed out and was sent
        // again, the node's late answer arriving now) and is not this one's.
        const uint8_t cs = command_specifier(f.data[0]);
        const bool names_object = cs == kScsInitiateUpload || cs == kScsInitiateDownload || cs == kCsAbort;
        if (names_object && (f.data[1] != (index & 0xFF) || f.data[2] != (index >> 8) || f.data[3] != sub)) {
          ++stale_responses_;
          continue;
        }
        if (command_specifier(f.data[0]) == kCsAbort)
          throw SdoAbortError(dir, node_, index, sub, u32_at(f.data + 4), false);
        return f;
      }
      if (options_.other_frame) options_.other_frame(f);
    }
    const int64_t now = clock_.now_ns();
    if (now >= deadline_ns)
      fail(dir, index, sub, abort_code::kTimeout,
           "no response in " + std::to_string(options_.timeout_us / 1000) + " ms");
    if (options_.between_polls) options_.between_polls();
    clock_.sleep_until(std::min(deadline_ns, now + options_.poll_interval_us * 1000));
  }
}

std::vector<uint8_t> SdoClient::upload(uint16_t index, uint8_t sub) {
  const auto dir = SdoDirection::Upload;
  send(make_frame(sdo_request_cob_id(node_), kCcsInitiateUpload << 5, index, sub), dir, index, sub);
  can::Frame r = await_response(dir, index, sub);
  if (command_specifier(r.data[0]) != kScsInitiateUpload)
    fail(dir, index, sub, abort_code::kCommandSpecifier, "expected initiate upload response");
  if (index_of(r) != index || sub_of(r) != sub)
    fail(dir, index, sub, abort_code::kCommandSpecifier, "response names " + od_address(index_of(r), sub_of(r)));
  ++transfers_;
  if (expedited_bit(r.data[0])) {
    const uint8_t n = expedited_size(r.data[0]);
    return std::vector<uint8_t>(r.data + 4, r.data + 4 + n);
  }
  const bool size_known = size_bit(r.data[0]);
  const size_t expected = size_known ? u32_at(r.data + 4) : 0;
  if (expected > options_.max_upload_bytes)
    fail(dir, index, sub, abort_code::kOutOfMemory, "indicated size " + std::to_string(expected) + " bytes");
  std::vector<uint8_t> data;
  bool toggle = false;
  for (;;) {
    can::Frame req;
    req.id = sdo_request_cob_id(node_);
    req.len = 8;
    req.data[0] = static_cast<uint8_t>((kCcsUploadSegment << 5) | (toggle ? 0x10 : 0));
    send(req, dir, index, sub);
    r = await_response(dir, index, sub);
    if (command_specifier(r.data[0]) != kScsUploadSegment)
      fail(dir, index, sub, abort_code::kCommandSpecifier, "expected upload segment response");
    if (toggle_bit(r.data[0]) != toggle)
      fail(dir, index, sub, abort_code::kToggleBit, std::string("expected toggle ") + (toggle ? "1" : "0"));
    const uint8_t n = segment_size(r.data[0]);
    data.insert(data.end(), r.data + 1, r.data + 1 + n);
    if ((size_known && data.size() > expected) || data.size() > options_.max_upload_bytes)
      fail(dir, index, sub, abort_code::kLengthTooHigh,
           "received " + std::to_string(data.size()) + " bytes, indicated " + std::to_string(expected));
    if (last_segment(r.data[0])) {
      if (size_known && data.size() != expected)
        fail(dir, index, sub, abort_code::kLengthMismatch,
             "received " + std::to_string(data.size()) + " bytes, indicated " + std::to_string(expected));
      return data;
    }
    toggle = !toggle;
  }
}

void SdoClient::download(uint16_t index, uint8_t sub, const std::vector<uint8_t>& data) {
  const auto dir = SdoDirection::Download;
  const uint32_t cob = sdo_request_cob_id(node_);
  if (!data.empty() && data.size() <= 4) {
    const uint8_t b0 = static_cast<uint8_t>((kCcsInitiateDownload << 5) | ((4 - data.size()) << 2) | 0x03);
    can::Frame req = make_frame(cob, b0, index, sub);
    std::copy(data.begin(), data.end(), req.data + 4);
    send(req, dir, index, sub);
  } else {
    can::Frame req = make_frame(cob, (kCcsInitiateDownload << 5) | 0x01, index, sub);
    put_u32(req.data + 4, static_cast<uint32_t>(data.size()));
    send(req, dir, index, sub);
  }
  can::Frame r = await_response(dir, index, sub);
  if (command_specifier(r.data[0]) != kScsInitiateDownload)
    fail(dir, index, sub, abort_code::kCommandSpecifier, "expected initiate download response");
  if (index_of(r) != index || sub_of(r) != sub)
    fail(dir, index, sub, abort_code::kCommandSpecifier, "response names " + od_address(index_of(r), sub_of(r)));
  if (!data.empty() && data.size() <= 4) {
    ++transfers_;
    return;
  }
  bool toggle = false;
  size_t offset = 0;
  do {
    const size_t n = std::min<size_t>(7, data.size() - offset);
    const bool last = offset + n == data.size();
    send(segment_frame(cob, kCcsDownloadSegment, toggle, data.data() + offset, static_cast<uint8_t>(n), last), dir,
         index, sub);
    r = await_response(dir, index, sub);
    if (command_specifier(r.data[0]) != kScsDownloadSegment)
      fail(dir, index, sub, abort_code::kCommandSpecifier, "expected download segment response");
    if (toggle_bit(r.data[0]) != toggle)
      fail(dir, index, sub, abort_code::kToggleBit, std::string("expected toggle ") + (toggle ? "1" : "0"));
    offset += n;
    toggle = !toggle;
  } while (offset < data.size());
  ++transfers_;
}

uint64_t SdoClient::upload_integer(uint16_t index, uint8_t sub, bool sign_extend) {
  const std::vector<uint8_t> b = upload(index, sub);
  if (b.empty() || b.size() > 8)
    throw Error("SDO upload " + od_address(index, sub) + " from node " + std::to_string(node_) + ": " +
                std::to_string(b.size()) + " bytes is not an integer");
  uint64_t v = 0;
  for (size_t i = 0; i < b.size(); ++i) v |= static_cast<uint64_t>(b[i]) << (8 * i);
  if (sign_extend && b.size() < 8 && ((v >> (8 * b.size() - 1)) & 1)) v |= ~uint64_t{0} << (8 * b.size());
  return v;
}

uint64_t SdoClient::upload_unsigned(uint16_t index, uint8_t sub) { return upload_integer(index, sub, false); }

int64_t SdoClient::upload_signed(uint16_t index, uint8_t sub) {
  return static_cast<int64_t>(upload_integer(index, sub, true));
}

std::string SdoClient::upload_string(uint16_t index, uint8_t sub) {
  const std::vector<uint8_t> b = upload(index, sub);
  return std::string(b.begin(), b.end());
}

void SdoClient::download_integer(uint16_t index, uint8_t sub, int64_t value, size_t size) {
  if (size != 1 && size != 2 && size != 4 && size != 8)
    throw Error("SDO download " + od_address(index, sub) + ": size must be 1, 2, 4 or 8 bytes, got " +
                std::to_string(size));
  if (size < 8) {
    const int64_t bits = static_cast<int64_t>(8 * size);
    const int64_t lo = -(int64_t{1} << (bits - 1)), hi = (int64_t{1} << bits) - 1;
    if (value < lo || value > hi)
      throw Error("SDO download " + od_address(index, sub) + ": value " + std::to_string(value) + " does not fit " +
                  std::to_string(size) + " byte(s)");
  }
  std::vector<uint8_t> b(size);
  for (size_t i = 0; i < size; ++i) b[i] = static_cast<uint8_t>(static_cast<uint64_t>(value) >> (8 * i));
  download(index, sub, b);
}

}  // namespace bws::canopen
