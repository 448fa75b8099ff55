#include "hardware/canopen/sdo_server.hpp"

#include "core/error.hpp"
#include "hardware/canopen/cob_id.hpp"
#include "hardware/canopen/sdo_abort.hpp"
#include "hardware/canopen/sdo_protocol.hpp"

#include <algorithm>

namespace bws::canopen {

using namespace sdo;

SdoServer::SdoServer(can::Bus& bus, ObjectDictionary& od, uint8_t node) : bus_(bus), od_(od), node_(node) {
  if (!valid_node_id(node)) throw Error("SDO server: node id " + std::to_string(node) + " is outside 1..127");
}

bool SdoServer::on_frame(const can::Frame& f) {
  if (f.id != sdo_request_cob_id(node_) || (f.flags & (can::Frame::kRemote | can::Frame::kExtended | can::Frame::kError)))
    return false;
  ++requests_;
  if (f.len != 8) {
    // Too short to carry a multiplexer: answer for the transfer in progress.
    abort(abort_code::kCommandSpecifier);
    return true;
  }
  switch (command_specifier(f.data[0])) {
    case kCcsInitiateDownload: start_download(f); break;
    case kCcsDownloadSegment: download_segment(f); break;
    case kCcsInitiateUpload: start_upload(f); break;
    case kCcsUploadSegment: upload_segment(f); break;
    case kCsAbort: mode_ = Mode::Idle; break;
    default:
      index_ = index_of(f);
      sub_ = sub_of(f);
      abort(abort_code::kCommandSpecifier);
  }
  return true;
}

void SdoServer::poll(const std::function<void(const can::Frame&)>& other) {
  can::Frame f;
  while (bus_.receive(f))
    if (!on_frame(f) && other) other(f);
}

void SdoServer::respond(const can::Frame& f) {
  if (!bus_.send(f)) ++send_failed_;
}

void SdoServer::abort(uint32_t code) {
  mode_ = Mode::Idle;
  ++aborts_sent_;
  last_abort_ = code;
  respond(abort_frame(sdo_response_cob_id(node_), index_, sub_, code));
}

void SdoServer::start_download(const can::Frame& f) {
  mode_ = Mode::Idle;
  index_ = index_of(f);
  sub_ = sub_of(f);
  const uint8_t b0 = f.data[0];
  if (expedited_bit(b0)) {
    const uint8_t n = expedited_size(b0);
    const std::vector<uint8_t> value(f.data + 4, f.data + 4 + n);
    if (const uint32_t code = od_.write(index_, sub_, value)) return abort(code);
    return respond(make_frame(sdo_response_cob_id(node_), kScsInitiateDownload << 5, index_, sub_));
  }
  // Segmented: refuse now what can be refused before any data moves.
  if (!od_.contains(index_, sub_))
    return abort(od_.has_index(index_) ? abort_code::kNoSubIndex : abort_code::kNoObject);
  size_known_ = size_bit(b0);
  expected_ = size_known_ ? u32_at(f.data + 4) : 0;
  if (size_known_ && expected_ > 65536) return abort(abort_code::kOutOfMemory);
  buffer_.clear();
  toggle_ = false;
  mode_ = Mode::Download;
  respond(make_frame(sdo_response_cob_id(node_), kScsInitiateDownload << 5, index_, sub_));
}

void SdoServer::download_segment(const can::Frame& f) {
  if (mode_ != Mode::Download) return abort(abort_code::kCommandSpecifier);
  const uint8_t b0 = f.data[0];
  if (toggle_bit(b0) != toggle_) return abort(abort_code::kToggleBit);
  const uint8_t n = segment_size(b0);
  buffer_.insert(buffer_.end(), f.data + 1, f.data + 1 + n);
  if (size_known_ && buffer_.size() > expected_) return abort(abort_code::kLengthTooHigh);
  if (!size_known_ && buffer_.size() > 65536) return abort(abort_code::kOutOfMemory);
  const uint8_t reply = static_cast<uint8_t>((kScsDownloadSegment << 5) | (toggle_ ? 0x10 : 0));
  if (last_segment(b0)) {
    if (size_known_ && buffer_.size() != expected_) return abort(abort_code::kLengthTooLow);
    if (const uint32_t code = od_.write(index_, sub_, buffer_)) return abort(code);
    mode_ = Mode::Idle;
  }
  toggle_ = !toggle_;
  can::Frame r;
  r.id = sdo_response_cob_id(node_);
  r.len = 8;
  r.data[0] = reply;
  respond(r);
}

void SdoServer::start_upload(const can::Frame& f) {
  mode_ = Mode::Idle;
  index_ = index_of(f);
  sub_ = sub_of(f);
  std::vector<uint8_t> value;
  if (const uint32_t code = od_.read(index_, sub_, value)) return abort(code);
  if (!value.empty() && value.size() <= 4) {
    const uint8_t b0 = static_cast<uint8_t>((kScsInitiateUpload << 5) | ((4 - value.size()) << 2) | 0x03);
    can::Frame r = make_frame(sdo_response_cob_id(node_), b0, index_, sub_);
    std::copy(value.begin(), value.end(), r.data + 4);
    return respond(r);
  }
  buffer_ = std::move(value);
  offset_ = 0;
  toggle_ = false;
  mode_ = Mode::Upload;
  can::Frame r = make_frame(sdo_response_cob_id(node_), (kScsInitiateUpload << 5) | 0x01, index_, sub_);
  put_u32(r.data + 4, static_cast<uint32_t>(buffer_.size()));
  respond(r);
}

void SdoServer::upload_segment(const can::Frame& f) {
  if (mode_ != Mode::Upload) return abort(abort_code::kCommandSpecifier);
  if (toggle_bit(f.data[0]) != toggle_) return abort(abort_code::kToggleBit);
  const size_t n = std::min<size_t>(7, buffer_.size() - offset_);
  const bool last = offset_ + n == buffer_.size();
  respond(segment_frame(sdo_response_cob_id(node_), kScsUploadSegment, toggle_, buffer_.data() + offset_,
                        static_cast<uint8_t>(n), last));
  offset_ += n;
  toggle_ = !toggle_;
  if (last) mode_ = Mode::Idle;
}

}  // namespace bws::canopen
