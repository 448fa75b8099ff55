#include "hardware/sim/sim_load_cell.hpp"

#include "bws/harness_force_t.hpp"
#include "core/error.hpp"

#include <cmath>
#include <utility>

namespace bws::sim {

using devices::Lifecycle;

SimLoadCell::SimLoadCell(Plant& plant, const DeviceConfig& config, std::string name)
    : plant_(plant), config_(config), name_(std::move(name)) {}

void SimLoadCell::configure() {
  validate(config_);
  lifecycle_ = Lifecycle::Configured;
}

void SimLoadCell::activate() {
  if (lifecycle_ != Lifecycle::Configured && lifecycle_ != Lifecycle::Active) {
    throw Error(name_ + ": activate() needs configure() first");
  }
  lifecycle_ = Lifecycle::Active;
  last_sequence_ = plant_.load_cell().latest().sequence - 1;  // the current reading counts as new
}

void SimLoadCell::deactivate() {
  if (lifecycle_ == Lifecycle::Active) lifecycle_ = Lifecycle::Configured;
}

devices::ForceReading SimLoadCell::read() {
  const LoadCellSample& s = plant_.load_cell().latest();
  const bool is_new = lifecycle_ == Lifecycle::Active && s.sequence != last_sequence_;
  const bool delivered = link_.deliver();
  devices::ForceReading r = last_;
  r.fresh = false;
  if (is_new && delivered) {
    last_sequence_ = s.sequence;
    r.t_us = s.t_ns / 1000;
    r.fresh = true;
    r.force_n = s.force_n;
    r.raw_counts = s.raw_counts;
    r.status = s.status;
  }
  const double age_s = static_cast<double>(plant_.t_ns() / 1000 - r.t_us) * 1e-6;
  r.status &= ~harness_force_t::STATUS_STALE;
  if (lifecycle_ != Lifecycle::Active || age_s > config_.watchdogs.force_stale_s) {
    r.status |= harness_force_t::STATUS_STALE;
  }
  last_ = r;
  return r;
}

}  // namespace bws::sim
