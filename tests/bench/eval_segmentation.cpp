// Evaluation (not a test): segmentation against the walker's true events at
// every speed 0.4..1.8 m/s for healthy and hemiplegic (Lovett III, IV), >= 400
// true cycles per condition, with the Measure IMU noise.
// Columns: hip-peak cycles found and false boundaries; median |heel-strike
// error| (the target); signed median heel-strike and toe-off errors
// (detected - true) and the stance share they make, true vs detected; the
// hip peak's signed median error and the half-width of its central 90 %.
// With --to-sweep it also re-segments the same runs at every
// SegmenterOptions::to_fraction 0..1 and prints the signed median toe-off
// error, the walker side of the choice made in docs/kinematics.md (the real
// side is eval_gait_events_real).
// Usage: eval_segmentation [seed] [--to-sweep]
#include "../kinematics/walker_run.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>

using namespace bws;
using namespace bws::kinematics;

namespace {

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  const auto k = static_cast<size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
  return v[k];
}
double median(std::vector<double> v) { return quantile(std::move(v), 0.5); }

// Stance share of the true and of the detected strides (HS -> TO -> HS on the
// same side), per side, over the whole run after t_from.
using PerSide = std::array<std::vector<double>, 2>;
void stance_shares(const test::WalkerRun& r, double t_from, PerSide& truth, PerSide& det) {
  for (Side side : kSides) {
    std::vector<std::pair<double, bool>> te, de;  // (time, is heel strike)
    for (const auto& e : r.events)
      if (e.side == side && e.t_s >= t_from && e.kind != subject::GaitEvent::Kind::HipPeak)
        te.push_back({e.t_s, e.kind == subject::GaitEvent::Kind::HeelStrike});
    for (const auto& e : r.seg.events)
      if (e.side == side && e.t_s >= t_from && e.kind != EventKind::HipPeak)
        de.push_back({e.t_s, e.kind == EventKind::HeelStrike});
    for (auto* v : {&te, &de}) {
      std::sort(v->begin(), v->end());
      auto& out = v == &te ? truth[index(side)] : det[index(side)];
      for (size_t i = 0; i + 2 < v->size(); ++i)
        if ((*v)[i].second && !(*v)[i + 1].second && (*v)[i + 2].second)
          out.push_back(100.0 * ((*v)[i + 1].first - (*v)[i].first) / ((*v)[i + 2].first - (*v)[i].first));
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  uint64_t seed = 1;
  bool to_sweep = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--to-sweep") == 0) to_sweep = true;
    else seed = std::strtoull(argv[i], nullptr, 10);
  }
  struct P {
    const char* name;
    subject::Profile p;
    subject::Lovett l;
  };
  const P profiles[] = {{"healthy", subject::Profile::Healthy, subject::Lovett::IV},
                        {"hemi-III", subject::Profile::Hemiplegic, subject::Lovett::III},
                        {"hemi-IV", subject::Profile::Hemiplegic, subject::Lovett::IV}};
  constexpr int kFractions = 11;
  std::printf("%-9s %5s %6s %7s %7s %8s %7s %7s %11s %11s %7s %8s\n", "profile", "speed", "cycles", "found%",
              "false%", "HSmed_ms", "HS_ms", "TO_ms", "stance%r/l", "detect%r/l", "HP_ms", "HP90_ms");
  bool all_ok = true;
  std::vector<std::vector<double>> sweep_rows;
  for (const P& pr : profiles) {
    for (int si = 0; si <= 7; ++si) {
      const double speed = (4 + 2 * si) / 10.0;  // exact decimals: 1.8 must not become 1.8000000000000003
      test::SegScore total;
      PerSide st_true, st_det;
      std::vector<std::vector<double>> to_by_fraction(kFractions);
      for (uint64_t run = 0; total.true_cycles < 400; ++run) {
        subject::WalkerConfig cfg;
        cfg.speed_mps = speed;
        cfg.profile = pr.p;
        cfg.severity = pr.l;
        test::WalkerRun r = test::run_walker(cfg, test::measure_noise(), seed * 1000 + run, 120.0);
        const double t_from = cfg.stand_s + 3.0;
        const auto sc = test::score(r, t_from);
        total.true_cycles += sc.true_cycles;
        total.found += sc.found;
        total.detected += sc.detected;
        total.false_boundaries += sc.false_boundaries;
        total.hs_err_s.insert(total.hs_err_s.end(), sc.hs_err_s.begin(), sc.hs_err_s.end());
        total.hs_signed_s.insert(total.hs_signed_s.end(), sc.hs_signed_s.begin(), sc.hs_signed_s.end());
        total.to_signed_s.insert(total.to_signed_s.end(), sc.to_signed_s.begin(), sc.to_signed_s.end());
        total.hp_signed_s.insert(total.hp_signed_s.end(), sc.hp_signed_s.begin(), sc.hp_signed_s.end());
        stance_shares(r, t_from, st_true, st_det);
        if (to_sweep) {
          for (int f = 0; f < kFractions; ++f) {
            SegmenterOptions o;
            o.to_fraction = f / 10.0;
            r.seg = segment_offline(r.angles, cfg.rate_hz, o);
            const auto s2 = test::score(r, t_from);
            to_by_fraction[f].insert(to_by_fraction[f].end(), s2.to_signed_s.begin(), s2.to_signed_s.end());
          }
        }
      }
      const double found = 100.0 * total.found / total.true_cycles;
      const double fals = 100.0 * total.false_boundaries / std::max(1, total.detected);
      const double hs_ms = 1000.0 * median(total.hs_err_s);
      const bool ok = found >= 99.5 && fals <= 0.5 && hs_ms <= 20.0;
      all_ok = all_ok && ok;
      // Hip peak (the cycle boundary): signed median, and the half-width of
      // the central 90 % of the signed errors (the jitter a cycle's start
      // and length carry into estimation datasets).
      const double hp_spread_ms =
          500.0 * (quantile(total.hp_signed_s, 0.95) - quantile(total.hp_signed_s, 0.05));
      std::printf("%-9s %5.1f %6d %7.2f %7.2f %8.1f %+7.1f %+7.1f %5.1f/%5.1f %5.1f/%5.1f %+7.1f %8.1f %s\n", pr.name,
                  speed, total.true_cycles, found, fals, hs_ms, 1000.0 * median(total.hs_signed_s),
                  1000.0 * median(total.to_signed_s), median(st_true[0]), median(st_true[1]), median(st_det[0]),
                  median(st_det[1]), 1000.0 * median(total.hp_signed_s), hp_spread_ms, ok ? "" : "  <- misses target");
      if (to_sweep) {
        std::vector<double> row;
        for (const auto& v : to_by_fraction) row.push_back(1000.0 * median(v));
        sweep_rows.push_back(row);
      }
    }
  }
  std::printf("targets: found >= 99.5 %%, false <= 0.5 %%, median heel-strike error <= 20 ms: %s\n",
              all_ok ? "all met" : "NOT all met");
  if (to_sweep) {
    std::printf("toe-off sweep: signed median toe-off error [ms] by to_fraction\n%-9s %5s", "profile", "speed");
    for (int f = 0; f < kFractions; ++f) std::printf(" %6.1f", f / 10.0);
    std::printf("\n");
    for (size_t i = 0; i < sweep_rows.size(); ++i) {
      std::printf("%-9s %5.1f", profiles[i / 8].name, (4 + 2 * (i % 8)) / 10.0);
      for (double v : sweep_rows[i]) std::printf(" %+6.0f", v);
      std::printf("\n");
    }
  }
  return 0;
}
