#include "hardware/simcan/drive_host.hpp"

#include "core/error.hpp"

#include <cstdio>

namespace bws::simcan {

bool DriveHost::poll() {
  // Not Bridge::from_outside: a simulation frame may open or close the
  // session (and its bridge) in the middle of the batch.
  bool any = false;
  can::Frame f;
  while (outside_.receive(f)) {
    any = true;
    if (is_sim_frame(f)) on_sim_frame(f);
    else if (session_) session_->bridge.to_hub(f);
    else ++dropped_;
  }
  return any;
}

void DriveHost::refuse(const std::string& why) {
  ++errors_;
  last_error_ = why;
}

void DriveHost::on_sim_frame(const can::Frame& f) {
  try {
    handle(f);
  } catch (const Error& e) {
    refuse(e.what());
  }
}

void DriveHost::handle(const can::Frame& f) {
  char id[16];
  std::snprintf(id, sizeof id, "0x%03X", f.id);
  const std::string bad = std::string("simulation frame ") + id + " with " + std::to_string(f.len) + " bytes";
  switch (sim_kind(f)) {
    case SimFrame::Body:
      if (!decode(f, body_)) return refuse(bad + " is not a BODY frame");
      have_body_ = true;
      return;
    case SimFrame::Seed:
      if (!decode_seed(f, seed_)) return refuse(bad + " is not a SEED frame");
      return;
    case SimFrame::Start: {
      Start s;
      if (!decode(f, s)) return refuse(bad + " is not a START frame");
      return start(s);
    }
    case SimFrame::End: {
      uint32_t token = 0;
      if (!decode_end(f, token)) return refuse(bad + " is not an END frame");
      if (session_ && session_->token == token) {
        session_.reset();
        ++ended_;
      }
      return;
    }
    default: break;
  }
  if (!session_) return refuse(bad + " arrived with no session open (START first)");
  Session& s = *session_;
  switch (sim_kind(f)) {
    case SimFrame::Pelvis: {
      PelvisSample p;
      if (!decode(f, p)) return refuse(bad + " is not a PELVIS frame");
      const int64_t t_us = s.have_pelvis ? unwrap_us(p.t_us, s.pelvis_us) : p.t_us;
      s.side.push_walker_sample(static_cast<double>(t_us) * 1e-6, p.height_um * 1e-6);  // throws if out of order
      s.pelvis_us = t_us;
      s.have_pelvis = true;
      return;
    }
    case SimFrame::Step: {
      StepRequest r;
      if (!decode(f, r)) return refuse(bad + " is not a STEP frame");
      return step(r);
    }
    case SimFrame::Fault: {
      uint8_t index = 0;
      if (!decode_fault(f, index)) return refuse(bad + " is not a FAULT frame");
      const auto& names = DriveSide::fault_names();
      if (index >= names.size())
        return refuse("FAULT index " + std::to_string(index) + " is beyond the " + std::to_string(names.size()) +
                      " drive-side faults");
      s.side.inject(names[index]);
      return;
    }
    default: return refuse(bad + " is not one the drive process takes");
  }
}

void DriveHost::start(const Start& st) {
  if (session_ && session_->token == st.token) {
    // START repeated while our READY was on its way: answer again, keep the plant.
  } else {
    if (!have_body_) return refuse("START before BODY: the plant needs the subject's mass and standing height");
    session::PlantSetup setup;
    setup.device = device_;
    setup.body_mass_kg = body_.mass_g * 1e-3;
    setup.standing_pelvis_m = body_.standing_pelvis_um * 1e-6;
    setup.initial_lift_m = st.initial_lift_um * 1e-6;
    setup.seed = seed_;
    if (session_) ++ended_;  // a new engine session replaces one that never said END
    session_.reset();
    session_ = std::make_unique<Session>(outside_, setup, st.token);  // throws bws::Error for an invalid plant
    ++started_;
  }
  Ready r;
  r.token = st.token;
  r.faults = static_cast<uint8_t>(DriveSide::fault_names().size());
  outside_.send(encode(r));
  Truth t;
  t.force_mn = to_mn(session_->side.true_harness_force_n());
  t.pelvis_um = to_um(session_->side.true_pelvis_height_m());
  outside_.send(encode(t));
}

void DriveHost::step(const StepRequest& r) {
  constexpr uint16_t kMaxPlantAdvanceUs = 1000;  // the plant integrates at most 1 ms per step
  if (r.plant_advance_us > kMaxPlantAdvanceUs)
    return refuse("STEP plant advance " + std::to_string(r.plant_advance_us) + " us exceeds " +
                  std::to_string(kMaxPlantAdvanceUs) + " us");
  Session& s = *session_;
  s.node_us += r.node_advance_us;
  if (r.plant_advance_us > 0) {
    s.side.step(s.node_us, r.plant_advance_us * 1e-6);
    ++steps_;
  } else {
    s.side.service(s.node_us);
  }
  s.bridge.to_outside();
  Truth t;
  t.force_mn = to_mn(s.side.true_harness_force_n());
  t.pelvis_um = to_um(s.side.true_pelvis_height_m());
  outside_.send(encode(t));
  Ack a;
  a.lift_um = to_um(s.side.true_lift_position_m());
  a.sequence = r.sequence;
  outside_.send(encode(a));
}

}  // namespace bws::simcan
