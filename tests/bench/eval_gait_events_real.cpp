// Evaluation (not a test): the IMU gait-event detector on real walking.
// gaittoolbox S02: the whole raw recording (standing window included) runs
// through the same pipeline as `bws kinematics` (process_recording), and its
// heel strikes and toe-offs are compared with reference events from the
// trial's Vicon markers (Zeni et al. 2008, kinematics/marker_events.hpp).
// Only reference events where the pelvis walks straight are scored.
//
// Prints, for the default segmenter: every matched event with its error, the
// signed mean / median / max |error| per kind, and the stance share per stride
// (reference vs detected). Then sweeps of SegmenterOptions::to_fraction (the
// figure its default was chosen from, docs/kinematics.md, together with the
// virtual walker's from eval_segmentation --to-sweep) and hs_fraction.
// Usage: eval_gait_events_real PATH/TO/shared/data/real
#include "kinematics/kinematics_file.hpp"
#include "kinematics/marker_events.hpp"
#include "gaittoolbox_trials.hpp"
#include "kinematics/readers.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

using namespace bws;
using namespace bws::kinematics;

namespace {

struct Match {
  EventKind kind;
  Side side;
  double t_ref, err_s;
};

struct Summary {
  double mean_ms = 0, median_ms = 0, max_abs_ms = 0;
  int n = 0;
};

Summary summarise(const std::vector<Match>& m, EventKind kind) {
  std::vector<double> e;
  for (const Match& x : m)
    if (x.kind == kind) e.push_back(1000.0 * x.err_s);
  Summary s;
  s.n = static_cast<int>(e.size());
  if (e.empty()) return s;
  for (double v : e) s.mean_ms += v / s.n, s.max_abs_ms = std::max(s.max_abs_ms, std::abs(v));
  std::sort(e.begin(), e.end());
  s.median_ms = s.n % 2 ? e[s.n / 2] : 0.5 * (e[s.n / 2 - 1] + e[s.n / 2]);
  return s;
}

// Nearest detected event of the same kind and side within 0.3 s of each
// straight reference event.
std::vector<Match> match(const std::vector<MarkerEvent>& ref, const std::vector<GaitEventRecord>& det) {
  std::vector<Match> out;
  for (const MarkerEvent& r : ref) {
    if (!r.straight) continue;
    double best = 0.3;
    bool found = false;
    for (const GaitEventRecord& d : det) {
      if (d.kind != r.kind || d.side != r.side || std::abs(d.t_s - r.t_s) > std::abs(best)) continue;
      best = d.t_s - r.t_s;
      found = true;
    }
    if (found) out.push_back({r.kind, r.side, r.t_s, best});
  }
  return out;
}

// Stance share of each HS -> HS stride of `side` whose reference events are
// all straight: reference from the marker events, detected from the matched
// detected events at the same strides.
void print_stance(const std::vector<MarkerEvent>& ref, const std::vector<Match>& m, Side side) {
  std::vector<const MarkerEvent*> s;
  for (const MarkerEvent& r : ref)
    if (r.side == side) s.push_back(&r);
  auto det_time = [&](const MarkerEvent* r, double& t) {
    for (const Match& x : m)
      if (x.kind == r->kind && x.side == r->side && x.t_ref == r->t_s) return t = r->t_s + x.err_s, true;
    return false;
  };
  for (size_t i = 0; i + 2 < s.size(); ++i) {
    const MarkerEvent *a = s[i], *to = s[i + 1], *b = s[i + 2];
    if (a->kind != EventKind::HeelStrike || to->kind != EventKind::ToeOff || b->kind != EventKind::HeelStrike) continue;
    if (!a->straight || !to->straight || !b->straight) continue;
    double da, dto, db;
    const double ref_pct = 100.0 * (to->t_s - a->t_s) / (b->t_s - a->t_s);
    if (det_time(a, da) && det_time(to, dto) && det_time(b, db))
      std::printf("    %c stride at %6.2f s: stance %5.1f %% reference, %5.1f %% detected\n", side_letter(side), a->t_s,
                  ref_pct, 100.0 * (dto - da) / (db - da));
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: eval_gait_events_real PATH/TO/shared/data/real\n");
    return 2;
  }
  try {
    for (const GaittoolboxTrial& trial : bws::bench::gaittoolbox_trials(argv[1])) {
      if (trial.clip_first_raw_row < 0) throw Error(trial.dir + ": trial " + trial.name + " has no rawimu/ files matching its clip");
      const ImuRecording raw = read_gaittoolbox_raw(trial);
      std::vector<MarkerFrame> markers = read_gaittoolbox_markers(trial);
      const double clip_t0 = raw.frames.at(static_cast<size_t>(trial.clip_first_raw_row)).t_s;  // raw time of clip row 0
      for (MarkerFrame& f : markers) f.t_s += clip_t0;
      const std::vector<MarkerEvent> ref = zeni_events(markers);
      int n_straight = 0;
      for (const MarkerEvent& r : ref) n_straight += r.straight;
      std::printf("gaittoolbox %s (%s): %zu reference events from the Vicon markers, %d of them in straight walking\n",
                  trial.name.c_str(), trial.dir.c_str(), ref.size(), n_straight);

      const KinematicsOptions defaults;
      const KinematicsResult res = process_recording(raw, defaults);
      const std::vector<Match> m = match(ref, res.segmentation.events);
      std::printf("default segmenter (to_fraction %.2f, hs_fraction %.2f): detected - reference [ms]\n",
                  defaults.segmenter.to_fraction, defaults.segmenter.hs_fraction);
      for (const Match& x : m)
        std::printf("    %-11s %c at %6.2f s: %+6.0f\n", event_name(x.kind), side_letter(x.side), x.t_ref, 1000.0 * x.err_s);
      for (EventKind k : {EventKind::HeelStrike, EventKind::ToeOff}) {
        const Summary s = summarise(m, k);
        std::printf("  %-11s n %2d  mean %+6.1f  median %+6.1f  max|err| %5.1f ms\n", event_name(k), s.n, s.mean_ms,
                    s.median_ms, s.max_abs_ms);
      }
      for (Side side : kSides) print_stance(ref, m, side);

      // The same sweep for each rule's fraction; the other stays at its default.
      for (EventKind k : {EventKind::ToeOff, EventKind::HeelStrike}) {
        const bool to = k == EventKind::ToeOff;
        std::printf("%s rule sweep (SegmenterOptions::%s): detected - reference [ms]\n", event_name(k),
                    to ? "to_fraction" : "hs_fraction");
        std::printf("  %8s %4s %8s %8s %9s\n", "fraction", "n", "mean", "median", "max|err|");
        for (int i = 0; i <= 10; ++i) {
          KinematicsOptions o;
          (to ? o.segmenter.to_fraction : o.segmenter.hs_fraction) = i / 10.0;
          const Summary s = summarise(match(ref, process_recording(raw, o).segmentation.events), k);
          std::printf("  %8.1f %4d %+8.1f %+8.1f %9.1f\n", i / 10.0, s.n, s.mean_ms, s.median_ms, s.max_abs_ms);
        }
      }
    }
  } catch (const Error& e) {
    std::fprintf(stderr, "eval_gait_events_real: %s\n", e.what());
    return 1;
  }
  return 0;
}
