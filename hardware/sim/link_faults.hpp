#pragma once
// Fault switches every simulated device shares: the link to the device rather
// than the device itself. Stale: read() keeps returning the last data, not
// fresh. Dropout: the next N reads return nothing new. Heartbeat loss: the
// node's heartbeat stops (heartbeat_ok = false); its data freezes too.

namespace bws::sim {

struct LinkFaults {
  bool stale = false;
  int dropout_reads = 0;   // reads still to drop; counts down
  bool heartbeat_lost = false;

  // Called once per read(): true if this read delivers new data. Consumes one dropout.
  bool deliver() {
    if (dropout_reads > 0) {
      --dropout_reads;
      return false;
    }
    return !stale && !heartbeat_lost;
  }
};

}  // namespace bws::sim
