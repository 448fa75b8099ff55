#pragma once
// The simulation-only frames of `bws sim-drive` (docs/sim-drive.md): what the
// engine process and the drive process exchange besides CANopen when the
// plant lives in the other process. They exist ONLY in simulation: a real
// lift has no "pelvis height" or "advance the physics" message. They travel on
// the UDP bridge next to the CAN frames but never on the modelled CAN wire
// (the engine's and the drive's in-process hubs), so a simulated bus-off or
// a stopped SYNC does not stop the physics. COB-IDs 0x7F0..0x7F9 are unused by
// the CiA 301 predefined connection set (LSS is 0x7E4/0x7E5).
//
// All fields little-endian.
//   0x7F0 PELVIS   E->D  u32 walker sample time [us] (mod 2^32), i32 pelvis height [um]
//   0x7F1 STEP     E->D  u32 node clock advance [us], u16 plant advance [us] (0 = only
//                        let the nodes answer), u16 step sequence
//   0x7F2 TRUTH    D->E  i32 true harness force [mN], i32 true pelvis height [um]
//   0x7F3 ACK      D->E  i32 true lift position [um], u16 sequence of the STEP it ends
//   0x7F4 FAULT    E->D  u8 index into DriveSide::fault_names()
//   0x7F5 BODY     E->D  u32 body mass [g], i32 standing pelvis height [um]
//   0x7F6 SEED     E->D  u64 plant seed
//   0x7F7 START    E->D  i32 initial lift position [um], u32 session token
//   0x7F8 READY    D->E  u32 session token, u8 number of drive-side fault names
//   0x7F9 END      E->D  u32 session token

#include "hardware/can/bus.hpp"

#include <cstdint>

namespace bws::simcan {

enum class SimFrame : uint32_t {
  Pelvis = 0x7F0, Step = 0x7F1, Truth = 0x7F2, Ack = 0x7F3, Fault = 0x7F4,
  Body = 0x7F5, Seed = 0x7F6, Start = 0x7F7, Ready = 0x7F8, End = 0x7F9,
};

// True for a standard-id data frame in 0x7F0..0x7F9.
bool is_sim_frame(const can::Frame& f);
SimFrame sim_kind(const can::Frame& f);  // only for is_sim_frame(f)

struct PelvisSample { uint32_t t_us = 0; int32_t height_um = 0; };
struct StepRequest { uint32_t node_advance_us = 0; uint16_t plant_advance_us = 0; uint16_t sequence = 0; };
struct Truth { int32_t force_mn = 0; int32_t pelvis_um = 0; };
struct Ack { int32_t lift_um = 0; uint16_t sequence = 0; };
struct Body { uint32_t mass_g = 0; int32_t standing_pelvis_um = 0; };
struct Start { int32_t initial_lift_um = 0; uint32_t token = 0; };
struct Ready { uint32_t token = 0; uint8_t faults = 0; };

can::Frame encode(const PelvisSample& v);
can::Frame encode(const StepRequest& v);
can::Frame encode(const Truth& v);
can::Frame encode(const Ack& v);
can::Frame encode_fault(uint8_t index);
can::Frame encode(const Body& v);
can::Frame encode_seed(uint64_t seed);
can::Frame encode(const Start& v);
can::Frame encode(const Ready& v);
can::Frame encode_end(uint32_t token);

// Each returns false (out untouched) for a frame of another kind or length.
bool decode(const can::Frame& f, PelvisSample& out);
bool decode(const can::Frame& f, StepRequest& out);
bool decode(const can::Frame& f, Truth& out);
bool decode(const can::Frame& f, Ack& out);
bool decode_fault(const can::Frame& f, uint8_t& index);
bool decode(const can::Frame& f, Body& out);
bool decode_seed(const can::Frame& f, uint64_t& seed);
bool decode(const can::Frame& f, Start& out);
bool decode(const can::Frame& f, Ready& out);
bool decode_end(const can::Frame& f, uint32_t& token);

// Metres / newtons <-> the integer units above, rounded and saturated to int32.
int32_t to_um(double metres);
int32_t to_mn(double newtons);

// Walker sample time from the 32-bit wire value, given the previous full
// time (times increase by far less than 2^31 us between samples).
int64_t unwrap_us(uint32_t wire, int64_t previous_us);

}  // namespace bws::simcan
