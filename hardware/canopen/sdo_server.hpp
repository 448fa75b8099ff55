#pragma once
// SDO server (CiA 301 §7.2.4.3) answering from an ObjectDictionary, so a
// simulated node can be read and configured like a real one: expedited and
// segmented upload and download, toggle bit checked (abort 0x05030000),
// unknown command specifiers (including block transfer) aborted with
// 0x05040001, dictionary refusals (missing object, read-only, length,
// write-hook) sent as the abort code they return.
//
// Steps from its caller: on_frame() for each received frame, or poll() to
// drain a bus endpoint the server owns. One transfer at a time, as CiA 301
// allows per SDO channel; a new initiate request abandons an unfinished one.

#include "hardware/can/bus.hpp"
#include "hardware/canopen/object_dictionary.hpp"

#include <cstdint>
#include <functional>
#include <vector>

namespace bws::canopen {

class SdoServer {
 public:
  // Throws bws::Error if node is not 1..127.
  SdoServer(can::Bus& bus, ObjectDictionary& od, uint8_t node);

  // Handles the frame if it is an SDO request to this node; returns whether it was.
  bool on_frame(const can::Frame& f);
  // Receives every pending frame from the bus; frames that are not SDO requests
  // to this node go to `other` (if given).
  void poll(const std::function<void(const can::Frame&)>& other = {});

  uint8_t node() const { return node_; }
  uint64_t requests() const { return requests_; }
  uint64_t aborts_sent() const { return aborts_sent_; }
  uint32_t last_abort() const { return last_abort_; }
  uint64_t send_failed() const { return send_failed_; }  // responses the bus refused

 private:
  void start_download(const can::Frame& f);
  void download_segment(const can::Frame& f);
  void start_upload(const can::Frame& f);
  void upload_segment(const can::Frame& f);
  void respond(const can::Frame& f);
  void abort(uint32_t code);

  enum class Mode : uint8_t { Idle, Download, Upload };
  can::Bus& bus_;
  ObjectDictionary& od_;
  uint8_t node_;
  Mode mode_ = Mode::Idle;
  uint16_t index_ = 0;
  uint8_t sub_ = 0;
  bool toggle_ = false;
  bool size_known_ = false;
  size_t expected_ = 0;
  size_t offset_ = 0;
  std::vector<uint8_t> buffer_;
  uint64_t requests_ = 0, aborts_sent_ = 0, send_failed_ = 0;
  uint32_t last_abort_ = 0;
};

}  // namespace bws::canopen
