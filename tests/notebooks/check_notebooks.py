#!/usr/bin/python3
"""Executes the notebooks in notebooks/ on fixture sessions and checks their numbers.

usage: check_notebooks.py BWS_BINARY WORK_DIR

Fixture: tests/notebooks/short_study.lua (constant BWS then VCHA at 1.0 m/s,
10 captured cycles each), run with `bws run --sim` for three made-up subjects
(different height, mass, paretic side and seed). Each notebook runs under
`/usr/bin/python3 -m jupyter nbconvert --execute` with its environment
variables; its output file is then checked against numbers this script
computes on its own, from the raw CSV rows and log bytes with the standard
library only (no pandas, no numpy, no session_metrics.py), so a wrong formula
in the notebooks makes this test fail.

Tolerances: values computed here from the same recorded doubles by the same
definition agree to rounding, so they must match within 1e-6 (relative for
F, absolute otherwise: deg, %, mm, or CoM/height [1] as named). The
whole-session estimation RMSE must also match the engine's own running score
in manifest.json within 1e-6 mm, a check against code outside this project
folder.
"""
import bisect
import csv
import json
import math
import os
import shutil
import statistics
import struct
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.dirname(os.path.dirname(HERE))
NOTEBOOKS = os.path.join(SOURCE, "notebooks")
PROTOCOL = os.path.join(HERE, "short_study.lua")
PYTHON = "/usr/bin/python3"
TOL = 1e-6

SUBJECTS = [  # (pseudonym, height, leg, mass, paretic side, seed)
    ("SIM-NB-01", 1.60, 0.84, 62, "right", 11),
    ("SIM-NB-02", 1.72, 0.91, 74, "left", 12),
    ("SIM-NB-03", 1.84, 0.97, 86, "right", 13),
]

failures = []


def check(ok, what):
    if not ok:
        failures.append(what)
        print("FAIL:", what)


def close(a, b, tol, what):
    ok = a is not None and b is not None and math.isfinite(a) and math.isfinite(b) and abs(a - b) <= tol
    check(ok, "%s: notebook %r, expected %r (tolerance %g)" % (what, a, b, tol))


def run(cmd, env=None, expect=0):
    p = subprocess.run(cmd, cwd=SOURCE, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if expect is not None and p.returncode != expect:
        print(p.stdout[-4000:])
        sys.exit("command %s exited %d, expected %d" % (" ".join(cmd), p.returncode, expect))
    return p


# ---------------------------------------------------------------- fixture

def make_sessions(bws, work):
    run([bws, "check", PROTOCOL])          # ends, nothing clipped
    sessions = os.path.join(work, "sessions")
    out = []
    for name, h, leg, mass, side, seed in SUBJECTS:
        subject = os.path.join(work, name + ".json")
        with open(subject, "w") as f:
            json.dump({"format": "bws-subject-1", "pseudonym": name, "height_m": h, "leg_length_m": leg,
                       "mass_kg": mass, "paretic_side": side, "lovett": "III"}, f)
        p = run([bws, "run", PROTOCOL, "--sim", "--subject", subject, "--seed", str(seed), "--out", sessions])
        out.append(p.stdout.strip().splitlines()[-1])
        check(os.path.exists(os.path.join(out[-1], "manifest.json")), "bws run printed a session folder: %s" % out[-1])
    return out


def execute(notebook, work, env_extra, expect_ok=True):
    env = dict(os.environ, PYDEVD_DISABLE_FILE_VALIDATION="1", BWS_NOTEBOOK_DIR=NOTEBOOKS, **env_extra)
    outdir = os.path.join(work, "executed")
    cmd = [PYTHON, "-m", "jupyter", "nbconvert", "--to", "notebook", "--execute", "--output-dir", outdir,
           "--ExecutePreprocessor.timeout=600", os.path.join(NOTEBOOKS, notebook)]
    p = subprocess.run(cmd, cwd=NOTEBOOKS, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if expect_ok and p.returncode != 0:
        print(p.stdout[-6000:])
        sys.exit("%s failed to execute (exit %d)" % (notebook, p.returncode))
    return p


# ---------------------------------------------------------------- independent readers

def rows(session, channel):
    with open(os.path.join(session, "csv", channel + ".csv"), newline="") as f:
        return list(csv.DictReader(f))


def sd(values):
    return statistics.stdev(values) if len(values) > 1 else math.nan


class Raw:
    """The channels the checks need, as plain lists."""

    def __init__(self, session):
        self.dir = session
        with open(os.path.join(session, "manifest.json")) as f:
            self.manifest = json.load(f)
        self.height = float(self.manifest["subject"]["height_m"])
        self.paretic = {"right": 0, "left": 1}[self.manifest["subject"]["paretic_side"]]
        self.cycles = [(int(r["side"]), int(r["index"]), float(r["start_s"]), float(r["end_s"]),
                        float(r["duration_s"]), float(r["stance_pct"])) for r in rows(session, "BWS_GAIT_CYCLE")]
        self.joints = [(int(r["utime_us"]) / 1e6, [float(r["hip_deg_0_0"]), float(r["hip_deg_1_0"])],
                        [float(r["knee_deg_0_0"]), float(r["knee_deg_1_0"])], [r["valid_0"] == "1", r["valid_1"] == "1"])
                       for r in rows(session, "BWS_JOINTS")]
        self.foot = [(int(r["utime_us"]) / 1e6, [r["stance_0"] == "1", r["stance_1"] == "1"])
                     for r in rows(session, "BWS_FOOT")]
        truth = rows(session, "BWS_TRUTH")
        self.truth_us = [int(r["utime_us"]) for r in truth]
        self.truth_t = [u / 1e6 for u in self.truth_us]
        self.truth_h = [float(r["com_height_m"]) for r in truth]
        self.preds = [(int(r["utime_us"]), int(r["side"]), int(r["cycle_index"]), float(r["body_height_m"]),
                       float(r["duration_s"]), [float(r["height_norm_%d" % i]) for i in range(100)])
                      for r in rows(session, "BWS_COM_PREDICTION")]

    def in_condition(self, side, a, b):
        return [c for c in self.cycles if c[0] == side and c[2] >= a and c[3] <= b]

    def rom(self, side, cycle):
        hip = [j[1][side] for j in self.joints if j[3][side] and cycle[2] <= j[0] <= cycle[3]]
        knee = [j[2][side] for j in self.joints if j[3][side] and cycle[2] <= j[0] <= cycle[3]]
        return max(hip) - min(hip), max(knee) - min(knee)

    def insole_stance(self, side, a, b):
        hs, to = [], []
        for prev, cur in zip(self.foot, self.foot[1:]):
            if cur[1][side] and not prev[1][side]:
                hs.append(cur[0])
            if prev[1][side] and not cur[1][side]:
                to.append(cur[0])
        out = []
        for x, y in zip(hs, hs[1:]):
            t = [v for v in to if x < v < y]
            if t and x >= a and y <= b:
                out.append(100.0 * (t[0] - x) / (y - x))
        return out

    def truth_at(self, t):
        k = bisect.bisect_left(self.truth_t, t)
        if self.truth_t[k] == t:
            return self.truth_h[k]
        t0, t1 = self.truth_t[k - 1], self.truth_t[k]
        return self.truth_h[k - 1] + (t - t0) / (t1 - t0) * (self.truth_h[k] - self.truth_h[k - 1])

    def com_peak_differences(self, a, b):
        out = []
        for c in self.in_condition(1 - self.paretic, a, b):
            curve = [self.truth_at(c[2] + i / 100.0 * c[4]) / self.height for i in range(100)]
            middle = curve[20:81]
            split = 20 + middle.index(min(middle))
            out.append(max(curve[:split]) - max(curve[split:]))
        return out

    def rmse_mm(self, a, b):
        ends = {(c[0], c[1]): c[3] for c in self.cycles}
        sq, n = 0.0, 0
        for us, t, h in zip(self.truth_us, self.truth_t, self.truth_h):
            if not a <= t <= b:
                continue
            live = [p for p in self.preds if p[0] <= us]
            if not live:
                continue
            p = live[-1]
            start = ends.get((p[1], p[2] - 1))
            if start is None:
                continue
            u = (t - start) / p[4] * 100.0
            if u < 0 or u > 100:
                continue
            if u >= 99:
                v = p[5][99]
            else:
                j = int(u)
                v = p[5][j] + (u - j) * (p[5][j + 1] - p[5][j])
            sq += (v * p[3] - h) ** 2
            n += 1
        return math.sqrt(sq / n) * 1e3, n


def f_statistic(groups):
    """One-way ANOVA F from the sums of squares (not scipy's f_oneway)."""
    values = [v for g in groups for v in g]
    grand = sum(values) / len(values)
    between = sum(len(g) * (sum(g) / len(g) - grand) ** 2 for g in groups)
    within = sum((v - sum(g) / len(g)) ** 2 for g in groups for v in g)
    df_b, df_w = len(groups) - 1, len(values) - len(groups)
    return (between / df_b) / (within / df_w), df_b, df_w


def f_pvalue(f, df_b, df_w):
    """Upper tail of the F distribution: the regularised incomplete beta
    I_x(df_w/2, df_b/2) at x = df_w / (df_w + df_b F), by Simpson's rule after
    t = 1 - u^2, which removes the (1 - t)^(b - 1) endpoint singularity."""
    a, b = df_w / 2.0, df_b / 2.0
    x = df_w / (df_w + df_b * f)

    def g(u):  # the integrand t^(a-1) (1-t)^(b-1) dt in u
        t = 1.0 - u * u
        return 0.0 if t <= 0.0 else 2.0 * t ** (a - 1) * u ** (2 * b - 1)
    n = 20000
    lo = math.sqrt(1.0 - x)
    h = (1.0 - lo) / n
    s = g(lo) + g(1.0) + sum((4 if i % 2 else 2) * g(lo + i * h) for i in range(1, n))
    beta = math.exp(math.lgamma(a) + math.lgamma(b) - math.lgamma(a + b))
    return s * h / 3.0 / beta


# ---------------------------------------------------------------- checks

def check_session_analysis(out, raw):
    with open(out) as f:
        doc = json.load(f)
    check(doc["python"] == PYTHON, "session_analysis ran under %s, not %s" % (doc["python"], PYTHON))
    conds = {c["condition"]: c for c in doc["conditions"]}
    check(sorted(conds) == ["constant-1.0", "vcha-1.0"], "conditions = manifest segments: %s" % sorted(conds))
    for seg in raw.manifest["segments"]:
        c = conds[seg["name"]]
        a, b = seg["start_s"], seg["end_s"]
        check(c["strategy"] == seg["name"].split("-")[0], "%s: strategy %s" % (seg["name"], c["strategy"]))
        close(c["speed_mps"], 1.0, 0.01, "%s: mean belt speed [m/s]" % seg["name"])
        means = {}
        for k, side in enumerate(("right", "left")):
            cyc = raw.in_condition(k, a, b)
            check(8 <= len(cyc) <= 12 and c[side + "_cycles"] == len(cyc),
                  "%s %s: %s cycles, expected %d (8..12)" % (seg["name"], side, c[side + "_cycles"], len(cyc)))
            roms = [raw.rom(k, x) for x in cyc]
            for j, joint in enumerate(("hip", "knee")):
                vals = [r[j] for r in roms]
                close(c["%s_%s_rom_deg_mean" % (side, joint)], statistics.fmean(vals), TOL,
                      "%s %s %s ROM mean [deg]" % (seg["name"], side, joint))
                close(c["%s_%s_rom_deg_sd" % (side, joint)], sd(vals), TOL,
                      "%s %s %s ROM SD [deg]" % (seg["name"], side, joint))
            kin = statistics.fmean(x[5] for x in cyc)
            close(c[side + "_stance_pct_kinematics_mean"], kin, TOL, "%s %s stance kinematics [%%]" % (seg["name"], side))
            close(c[side + "_swing_pct_kinematics_mean"], 100 - kin, TOL, "%s %s swing kinematics [%%]" % (seg["name"], side))
            ins = raw.insole_stance(k, a, b)
            close(c[side + "_stance_pct_insole_mean"], statistics.fmean(ins), TOL,
                  "%s %s stance insole [%%]" % (seg["name"], side))
            close(c[side + "_stance_pct_insole_sd"], sd(ins), TOL, "%s %s stance insole SD [%%]" % (seg["name"], side))
            means[k] = (kin, statistics.fmean(ins))
        for j, src in enumerate(("kinematics", "insole")):
            p, q = means[raw.paretic][j], means[1 - raw.paretic][j]
            close(c["stance_asymmetry_pct_" + src], 100 * abs(p - q) / (0.5 * (p + q)), TOL,
                  "%s stance asymmetry %s [%%]" % (seg["name"], src))
        diffs = raw.com_peak_differences(a, b)
        close(c["com_peak_difference_norm_mean"], statistics.fmean(diffs), 1e-9,
              "%s CoM peak difference [1]" % seg["name"])
        check(c["com_cycles"] == len(diffs), "%s CoM cycles %s, expected %d" % (seg["name"], c["com_cycles"], len(diffs)))
        mean_curve = doc["com_curve_mean"][seg["name"]]
        check(0.4 < min(mean_curve) and max(mean_curve) < 0.7, "%s CoM/height curve within (0.4, 0.7)" % seg["name"])
        rmse, n = raw.rmse_mm(a, b)
        close(c["estimation_rmse_mm"], rmse, TOL, "%s estimation RMSE [mm]" % seg["name"])
        check(c["estimation_samples"] == n, "%s scored samples %s, expected %d" % (seg["name"], c["estimation_samples"], n))
    close(doc["whole_session_rmse_mm"], raw.manifest["estimation"]["rmse_vs_truth_mm"], TOL,
          "whole-session RMSE against the engine's score in manifest.json [mm]")


def walk_log(path):
    """[(offset, channel)] of an intact log, by its headers."""
    with open(path, "rb") as f:
        data = f.read()
    pos, out = 0, []
    while pos < len(data):
        sync, _, _, clen, dlen = struct.unpack_from(">IqqII", data, pos)
        assert sync == 0xEDA1DA01, "fixture log damaged at byte %d" % pos
        out.append((pos, data[pos + 28:pos + 28 + clen].decode()))
        pos += 28 + clen + dlen
    return out


def check_log_reader(out, session):
    with open(out) as f:
        doc = json.load(f)
    events = walk_log(os.path.join(session, "events.lcmlog"))
    counts = {}
    for _, ch in events:
        counts[ch] = counts.get(ch, 0) + 1
    check(doc["counts"] == counts, "per-channel counts %s, expected %s" % (doc["counts"], counts))
    check(doc["skipped_intact"] == [], "intact log has no skipped regions: %s" % doc["skipped_intact"])
    for ch, n in counts.items():
        with open(os.path.join(session, "csv", ch + ".csv")) as f:
            lines = sum(1 for _ in f) - 1
        cmp = doc["comparison"].get(ch)
        check(cmp is not None and cmp["rows_log"] == n and cmp["rows_csv"] == lines and cmp["columns_equal"]
              and cmp["mismatched_cells"] == 0, "%s: log vs CSV %s (log %d events, CSV %d rows)" % (ch, cmp, n, lines))
    dmg = doc["damage"]
    offsets = [o for o, _ in events][:dmg["events_intact"]]
    nxt = {o: n for o, n in zip(offsets, offsets[1:] + [dmg["cut_at"]])}
    check(len(dmg["corruptions"]) == 3 and len(dmg["skipped"]) == 3, "three corruptions, three skips: %s" % dmg)
    for c, s in zip(dmg["corruptions"], dmg["skipped"]):
        # each damaged event is skipped whole: from its sync word to the next event (or the cut)
        check(s[0] == c["offset"] and s[1] == nxt[c["offset"]] - c["offset"],
              "skip %s for corruption %s: expected offset %d length %d" % (s, c, c["offset"], nxt[c["offset"]] - c["offset"]))
    check("sync" in dmg["skipped"][0][2] and "truncated" in dmg["skipped"][2][2], "skip reasons %s" % dmg["skipped"])
    check(dmg["lost"] == [c["offset"] for c in dmg["corruptions"]] and dmg["events_read"] == dmg["events_intact"] - 3,
          "lost events %s" % dmg["lost"])


def paretic_values(raw):
    """{strategy: {"knee": [per-cycle knee ROM], "hip": [...]}} of the paretic side."""
    out = {}
    for seg in raw.manifest["segments"]:
        cyc = raw.in_condition(raw.paretic, seg["start_s"], seg["end_s"])
        roms = [raw.rom(raw.paretic, x) for x in cyc]
        out[seg["name"].split("-")[0]] = {"hip": [r[0] for r in roms], "knee": [r[1] for r in roms]}
    return out


def check_strategy(out, raws, level):
    with open(out) as f:
        doc = json.load(f)
    tests = {t["metric"]: t for t in doc["tests"]}
    check(all(t["level"] == level and abs(t["speed_mps"] - 1.0) < 1e-9 for t in doc["tests"]) and len(tests) >= 4,
          "ANOVA across %s at 1.0 m/s: %s" % (level, doc["tests"]))
    vals = [paretic_values(r) for r in raws]
    for joint in ("hip", "knee"):
        t = tests.get("%s_rom_paretic_deg" % joint)
        if t is None:
            check(False, "no ANOVA for %s ROM" % joint)
            continue
        if level == "subjects":
            groups = [[statistics.fmean(v[s][joint]) for v in vals] for s in ("constant", "vcha")]
        else:
            groups = [vals[0][s][joint] for s in ("constant", "vcha")]
        f, df_b, df_w = f_statistic(groups)
        check(t["n_constant"] == len(groups[0]) and t["n_vcha"] == len(groups[1]),
              "%s: n %s/%s, expected %d/%d" % (joint, t["n_constant"], t["n_vcha"], len(groups[0]), len(groups[1])))
        close(t["mean_constant"], statistics.fmean(groups[0]), TOL, "%s ROM constant mean [deg]" % joint)
        close(t["mean_vcha"], statistics.fmean(groups[1]), TOL, "%s ROM VCHA mean [deg]" % joint)
        close(t["F"], f, TOL * max(1.0, f), "%s ROM F (relative)" % joint)
        close(t["p"], f_pvalue(f, df_b, df_w), 1e-6, "%s ROM p" % joint)


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    bws, work = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    sessions = make_sessions(bws, work)
    raws = [Raw(s) for s in sessions]
    out = os.path.join(work, "out")

    execute("session_analysis.ipynb", work, {"BWS_SESSION": sessions[0], "BWS_NOTEBOOK_OUT": out + "/session.json"})
    check_session_analysis(out + "/session.json", raws[0])
    # The second subject's paretic side is the left: the asymmetry and CoM cycles flip sides.
    execute("session_analysis.ipynb", work, {"BWS_SESSION": sessions[1], "BWS_NOTEBOOK_OUT": out + "/session2.json"})
    check_session_analysis(out + "/session2.json", raws[1])

    execute("log_reader.ipynb", work, {"BWS_SESSION": sessions[0], "BWS_NOTEBOOK_OUT": out + "/log.json"})
    check_log_reader(out + "/log.json", sessions[0])

    execute("strategy_comparison.ipynb", work, {"BWS_SESSIONS": os.path.join(work, "sessions"),
                                                "BWS_NOTEBOOK_OUT": out + "/strategy.json"})
    check_strategy(out + "/strategy.json", raws, "subjects")
    single = os.path.join(work, "single")
    os.makedirs(single)
    os.symlink(sessions[0], os.path.join(single, os.path.basename(sessions[0])))
    execute("strategy_comparison.ipynb", work, {"BWS_SESSIONS": single, "BWS_NOTEBOOK_OUT": out + "/single.json"})
    check_strategy(out + "/single.json", raws[:1], "cycles")

    # Bad input: a folder that is not a session fails with a message naming it.
    empty = os.path.join(work, "not-a-session")
    os.makedirs(empty)
    p = execute("session_analysis.ipynb", work, {"BWS_SESSION": empty}, expect_ok=False)
    check(p.returncode != 0 and "%s/manifest.json: no manifest.json" % empty in p.stdout,
          "a folder without manifest.json is refused by name (exit %d)" % p.returncode)

    if failures:
        print("%d check(s) failed" % len(failures))
        return 1
    print("all notebook checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
