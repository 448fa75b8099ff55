"""Per-condition gait metrics of one bws session, from its csv/ folder (pandas).

Shared by session_analysis.ipynb (one session, with plots) and
strategy_comparison.ipynb (many sessions, ANOVA), so both compute every
number the same way. Definitions (also in notebooks/README.md):

* Condition: a capture segment of manifest.json "segments" [start_s, end_s];
  a session without segments is one condition "session" over its cycles.
* A gait cycle (BWS_GAIT_CYCLE, hip-flexion peak to the next one) belongs to a
  condition when it lies wholly inside it (start_s >= start, end_s <= end).
* Hip / knee ROM of a cycle: max - min of BWS_JOINTS hip_deg_<s>_0 /
  knee_deg_<s>_0 over the samples with valid_<s> = 1 and start_s <= t <= end_s.
* Stance % (kinematics): BWS_GAIT_CYCLE stance_pct of those cycles; swing =
  100 - stance.
* Stance % (insole): BWS_FOOT stance_<s>; heel strike = first sample in
  contact, toe-off = first sample out of contact; a stride runs from one heel
  strike to the next and must hold a toe-off; strides wholly inside the
  condition count.
* Asymmetry: 100 |paretic - non-paretic| / (0.5 (paretic + non-paretic)) of
  the two sides' mean stance % (right vs left when no side is paretic).
* CoM / body height: BWS_TRUTH com_height_m interpolated at start_s + i/100
  duration_s (i = 0..99) of each non-paretic cycle (right when none is
  paretic), divided by the subject's height. The cycle's two peaks: the split
  is the lowest point in 20..80 % (double support); the first peak is the
  maximum before it, the second the maximum from it on; difference = first -
  second.
* Estimation error: every BWS_TRUTH sample in the condition is compared with
  the latest BWS_COM_PREDICTION published at or before it (utime); the
  prediction starts at the end of the cycle it came from (the previous
  cycle's end_s), point i lies at i/100 of its duration_s (linear between
  points, the last point held up to 100 %); samples past 100 % are not scored
  (as the engine's running score in manifest "estimation").
* Strategy / speed of a condition are measured inside it: the most frequent
  BWS_LIFT_CMD mode (1 constant, 2 vcha, 3 blend), mean beta and support
  ratio; mean BWS_TREADMILL actual_speed_mps.
"""
import json
import math
import os

import numpy as np
import pandas as pd

SIDES = ("right", "left")  # index 0, 1 as in the .lcm files
HIP_COLS = ["hip_flexion_deg_%d" % i for i in range(100)]   # BWS_GAIT_CYCLE curves
KNEE_COLS = ["knee_flexion_deg_%d" % i for i in range(100)]
NORM_COLS = ["height_norm_%d" % i for i in range(100)]       # BWS_COM_PREDICTION
MODES = {0: "idle", 1: "constant", 2: "vcha", 3: "blend", 4: "planned", 5: "hold", 6: "quick_stop"}


class SessionError(Exception):
    """A session folder that cannot be analysed; the message names the file."""


def mean_sd(values):
    """(mean, sample SD, n) of the finite values; SD is NaN for n < 2."""
    v = np.asarray([x for x in values if x is not None and np.isfinite(x)], dtype=float)
    if v.size == 0:
        return math.nan, math.nan, 0
    return float(v.mean()), float(v.std(ddof=1)) if v.size > 1 else math.nan, int(v.size)


class Session:
    """One session folder: the manifest and lazily read csv/<CHANNEL>.csv files."""

    def __init__(self, path):
        self.path = os.path.abspath(path)
        mpath = os.path.join(self.path, "manifest.json")
        try:
            with open(mpath) as f:
                self.manifest = json.load(f)
        except FileNotFoundError:
            raise SessionError("%s: no manifest.json (not a session folder?)" % mpath) from None
        except json.JSONDecodeError as e:
            raise SessionError("%s:%d: invalid JSON: %s" % (mpath, e.lineno, e.msg)) from None
        subject = self.manifest.get("subject")
        if not isinstance(subject, dict) or "height_m" not in subject:
            raise SessionError("%s: no \"subject\" with \"height_m\"" % mpath)
        self.subject = subject
        self.height_m = float(subject["height_m"])
        self.paretic = subject.get("paretic_side", "none")
        if self.paretic not in ("right", "left", "none"):
            raise SessionError("%s: subject paretic_side %r is not right, left or none"
                               % (mpath, self.paretic))
        self._csv = {}

    @property
    def id(self):
        return self.manifest.get("session_id", os.path.basename(self.path))

    def paretic_index(self):
        """Index of the paretic side, or None."""
        return None if self.paretic == "none" else SIDES.index(self.paretic)

    def nonparetic_index(self):
        p = self.paretic_index()
        return 0 if p is None else 1 - p

    def csv(self, channel, columns=None):
        """csv/<channel>.csv as a DataFrame, its time column utime_us, with t_s (seconds) added."""
        key = (channel, tuple(columns) if columns else None)
        if key not in self._csv:
            path = os.path.join(self.path, "csv", channel + ".csv")
            if not os.path.exists(path):
                raise SessionError("%s: missing (run `bws export %s --csv`?)" % (path, self.path))
            # utime_us: the session clock in microseconds (utime in sessions
            # written before 2026-12-25).
            with open(path) as f:
                time_column = "utime_us" if f.readline().startswith("utime_us,") else "utime"
            usecols = None if columns is None else [time_column] + [c for c in columns if c != time_column]
            try:
                df = pd.read_csv(path, usecols=usecols)
            except ValueError as e:
                raise SessionError("%s: %s" % (path, e)) from None
            df = df.rename(columns={time_column: "utime_us"})
            df["t_s"] = df["utime_us"] / 1e6
            self._csv[key] = df
        return self._csv[key]

    def conditions(self):
        """[(name, phase, start_s, end_s)] from manifest "segments"."""
        segs = self.manifest.get("segments") or []
        out = []
        for i, s in enumerate(segs):
            try:
                out.append((str(s["name"]), str(s.get("phase", "")), float(s["start_s"]), float(s["end_s"])))
            except (KeyError, TypeError, ValueError):
                raise SessionError("%s/manifest.json: segments[%d] needs name, start_s and end_s: %r"
                                   % (self.path, i, s)) from None
        if not out:
            gc = self.cycles()
            out.append(("session", "", float(gc.start_s.min()), float(gc.end_s.max())))
        return out

    def cycles(self):
        return self.csv("BWS_GAIT_CYCLE", ["side", "index", "start_s", "end_s", "duration_s", "stance_pct",
                                           "hip_rom_deg", "knee_rom_deg", "speed_mps"])

    def cycle_curves(self):
        """BWS_GAIT_CYCLE 100-point hip and knee flexion, same row index as cycles()."""
        return self.csv("BWS_GAIT_CYCLE", HIP_COLS + KNEE_COLS)


def cycles_in(gc, side, start_s, end_s):
    """BWS_GAIT_CYCLE rows of one side wholly inside [start_s, end_s]."""
    return gc[(gc.side == side) & (gc.start_s >= start_s) & (gc.end_s <= end_s)]


def cycle_rom(joints, side, cycles):
    """Per-cycle (hip ROM, knee ROM) [deg] from BWS_JOINTS (see module doc)."""
    ok = joints[joints["valid_%d" % side] == 1]
    t = ok.t_s.to_numpy()
    hip = ok["hip_deg_%d_0" % side].to_numpy()
    knee = ok["knee_deg_%d_0" % side].to_numpy()
    out = []
    for c in cycles.itertuples():
        lo, hi = np.searchsorted(t, c.start_s, "left"), np.searchsorted(t, c.end_s, "right")
        if hi - lo < 3:
            out.append((math.nan, math.nan))
        else:
            out.append((float(np.ptp(hip[lo:hi])), float(np.ptp(knee[lo:hi]))))
    return out


def insole_strides(foot, side):
    """[(heel_strike_s, toe_off_s, next_heel_strike_s)] from BWS_FOOT stance_<side>."""
    st = foot["stance_%d" % side].to_numpy().astype(bool)
    t = foot.t_s.to_numpy()
    change = np.flatnonzero(st[1:] != st[:-1]) + 1
    hs = t[change[st[change]]]
    to = t[change[~st[change]]]
    out = []
    for a, b in zip(hs[:-1], hs[1:]):
        k = np.searchsorted(to, a, "right")
        if k < to.size and to[k] < b:
            out.append((float(a), float(to[k]), float(b)))
    return out


def com_curves(truth, cycles, height_m):
    """CoM height / body height at 100 points per cycle: array (cycles, 100)."""
    t = truth.t_s.to_numpy()
    h = truth.com_height_m.to_numpy()
    rows = []
    for c in cycles.itertuples():
        pts = c.start_s + np.arange(100) / 100.0 * c.duration_s
        if pts[0] < t[0] or pts[-1] > t[-1]:
            continue
        rows.append(np.interp(pts, t, h) / height_m)
    return np.array(rows).reshape(-1, 100)


def two_peaks(curve):
    """(first peak, second peak, split index) of one 100-point CoM curve."""
    m = 20 + int(np.argmin(curve[20:81]))
    return float(curve[:m].max()), float(curve[m:].max()), m


def estimation_errors(truth, predictions, gc, start_s, end_s):
    """Prediction - truth [m] for every scored BWS_TRUTH sample in [start_s, end_s]."""
    ends = {(int(r.side), int(r.index)): float(r.end_s) for r in gc.itertuples()}
    preds = predictions.sort_values("utime_us", kind="stable")
    put = preds.utime_us.to_numpy()
    start = np.array([ends.get((int(a), int(b) - 1), math.nan)
                      for a, b in zip(preds.side, preds.cycle_index)])
    dur = preds.duration_s.to_numpy()
    bh = preds.body_height_m.to_numpy()
    y = preds[NORM_COLS].to_numpy(dtype=float)
    tr = truth[(truth.t_s >= start_s) & (truth.t_s <= end_s)]
    ut, ts, h = tr.utime_us.to_numpy(), tr.t_s.to_numpy(), tr.com_height_m.to_numpy()
    k = np.searchsorted(put, ut, "right") - 1   # latest prediction published at or before the sample
    have = k >= 0
    k, ts, h = k[have], ts[have], h[have]
    u = (ts - start[k]) / dur[k] * 100.0
    scored = np.isfinite(u) & (u >= 0.0) & (u <= 100.0)
    k, u, h = k[scored], u[scored], h[scored]
    j = np.minimum(np.floor(u).astype(int), 98)
    w = np.clip(u - j, 0.0, 1.0)                 # u >= 99: w = 1 holds the last point
    v = (1.0 - w) * y[k, j] + w * y[k, j + 1]
    return v * bh[k] - h


def analyze(session):
    """One flat dict per condition (see module doc), plus CoM curves and per-cycle values.

    Returns (rows, detail): rows is the per-condition table; detail[name] holds
    the per-cycle arrays for plots and the ANOVA across cycles."""
    s = session
    gc = s.cycles()
    joints = s.csv("BWS_JOINTS", ["hip_deg_0_0", "hip_deg_1_0", "knee_deg_0_0", "knee_deg_1_0",
                                  "valid_0", "valid_1"])
    foot = s.csv("BWS_FOOT", ["stance_0", "stance_1"])
    truth = s.csv("BWS_TRUTH", ["com_height_m"]) if os.path.exists(
        os.path.join(s.path, "csv", "BWS_TRUTH.csv")) else None
    pred_cols = ["side", "cycle_index", "body_height_m", "duration_s"] + ["height_norm_%d" % i for i in range(100)]
    preds = s.csv("BWS_COM_PREDICTION", pred_cols) if os.path.exists(
        os.path.join(s.path, "csv", "BWS_COM_PREDICTION.csv")) else None
    lift = s.csv("BWS_LIFT_CMD", ["mode", "beta", "support_ratio"])
    belt = s.csv("BWS_TREADMILL", ["actual_speed_mps"])
    strides = [insole_strides(foot, k) for k in (0, 1)]
    rows, detail = [], {}
    for name, phase, a, b in s.conditions():
        r = {"session": s.id, "subject": s.subject.get("pseudonym", ""), "paretic_side": s.paretic,
             "condition": name, "phase": phase, "start_s": a, "end_s": b}
        inside = lift[(lift.t_s >= a) & (lift.t_s <= b)]
        mode = int(inside["mode"].mode().iloc[0]) if len(inside) else -1
        r["strategy"] = MODES.get(mode, "mode %d" % mode)
        r["beta"] = float(inside.beta.mean())
        r["support_ratio"] = float(inside.support_ratio.mean())
        r["speed_mps"] = float(belt[(belt.t_s >= a) & (belt.t_s <= b)].actual_speed_mps.mean())
        d = {"hip_rom_deg": [None, None], "knee_rom_deg": [None, None], "stance_pct_kinematics": [None, None],
             "stance_pct_insole": [None, None], "hip_curves": [None, None], "knee_curves": [None, None]}
        stance_means = {}
        for k, side in enumerate(SIDES):
            cyc = cycles_in(gc, k, a, b)
            rom = cycle_rom(joints, k, cyc)
            hip = [x[0] for x in rom]
            knee = [x[1] for x in rom]
            r[side + "_cycles"] = int(len(cyc))
            for key, vals in (("hip_rom_deg", hip), ("knee_rom_deg", knee),
                              ("stance_pct_kinematics", cyc.stance_pct.tolist())):
                m, sd, _ = mean_sd(vals)
                r["%s_%s_mean" % (side, key)], r["%s_%s_sd" % (side, key)] = m, sd
            r[side + "_swing_pct_kinematics_mean"] = 100.0 - r[side + "_stance_pct_kinematics_mean"]
            ins = [100.0 * (to - hs) / (nx - hs) for hs, to, nx in strides[k] if hs >= a and nx <= b]
            m, sd, n = mean_sd(ins)
            r[side + "_strides_insole"] = n
            r[side + "_stance_pct_insole_mean"], r[side + "_stance_pct_insole_sd"] = m, sd
            r[side + "_swing_pct_insole_mean"] = 100.0 - m
            stance_means[k] = (r[side + "_stance_pct_kinematics_mean"], m)
            d["hip_rom_deg"][k], d["knee_rom_deg"][k] = hip, knee
            d["stance_pct_kinematics"][k], d["stance_pct_insole"][k] = cyc.stance_pct.tolist(), ins
            # Fig. 8 curves: the engine's 100-point resampling of each cycle.
            curves = s.cycle_curves().loc[cyc.index]
            d["hip_curves"][k] = curves[HIP_COLS].to_numpy()
            d["knee_curves"][k] = curves[KNEE_COLS].to_numpy()
        p = s.paretic_index()
        p, q = (0, 1) if p is None else (p, 1 - p)
        for j, src in enumerate(("kinematics", "insole")):
            x, y = stance_means[p][j], stance_means[q][j]
            r["stance_asymmetry_pct_" + src] = 100.0 * abs(x - y) / (0.5 * (x + y))
        r["com_cycles"] = 0
        r["com_peak_difference_norm_mean"] = r["com_peak_difference_norm_sd"] = math.nan
        r["com_range_mm_mean"] = math.nan
        d["com_curves"] = np.zeros((0, 100))
        d["com_peak_difference_norm"] = []
        if truth is not None:
            curves = com_curves(truth, cycles_in(gc, s.nonparetic_index(), a, b), s.height_m)
            diffs = [two_peaks(c)[0] - two_peaks(c)[1] for c in curves]
            r["com_cycles"] = int(len(curves))
            r["com_peak_difference_norm_mean"], r["com_peak_difference_norm_sd"], _ = mean_sd(diffs)
            r["com_range_mm_mean"] = mean_sd([float(np.ptp(c)) * s.height_m * 1e3 for c in curves])[0]
            d["com_curves"] = curves
            d["com_peak_difference_norm"] = diffs
        r["estimation_rmse_mm"] = r["estimation_max_error_mm"] = math.nan
        r["estimation_samples"] = 0
        if truth is not None and preds is not None and len(preds):
            e = estimation_errors(truth, preds, gc, a, b)
            if e.size:
                r["estimation_rmse_mm"] = float(np.sqrt(np.mean(e ** 2)) * 1e3)
                r["estimation_max_error_mm"] = float(np.abs(e).max() * 1e3)
                r["estimation_samples"] = int(e.size)
        rows.append(r)
        detail[name] = d
    return rows, detail
