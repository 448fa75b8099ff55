#pragma once
// The plant's devices brought up as LiftSession::start brings them up
// (configure, then activate), for tests that drive a plant without a session.
#include "session/simulation/plant_link.hpp"

namespace bws::test {

inline void start_devices(session::PlantLink& rig) {
  rig.lift().configure();
  rig.load_cell().configure();
  rig.treadmill().configure();
  rig.lift().activate();
  rig.load_cell().activate();
  rig.treadmill().activate();
}

}  // namespace bws::test
