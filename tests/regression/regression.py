#!/usr/bin/env python3
"""Replay-based regression tests (DESIGN.md §8): small logs made with the
virtual walker are replayed with `bws replay` and what the engine computes
from them is compared with golden outputs, within stated tolerances.

    regression.py check BWS            the ctest: replay every scenario, compare
    regression.py regen BWS            rewrite the goldens from today's engine and
                                       print every value that changed (deliberate)
    regression.py regen BWS --logs     also re-record the input logs first (after a
                                       message format change); then review and commit

Scenarios (SCENARIOS below) name how their input log was recorded (a `bws
simulate` or `bws run` command with a fixed seed), which replay options are
checked, and the golden file. Input logs are stripped to the streams replay
reads (sensors, devices, requests, protocol events) to keep the repository
small; no real recording is ever used here.

Tolerances (TOLERANCE below): the engine is deterministic and builds give
bit-identical results today, so the tolerances only absorb last-digit
differences a compiler or library update could bring (e.g. FMA contraction),
far below anything clinically visible: 1e-9 s for times, 1e-6 deg for angles,
1e-6 % for gait-phase shares, 1e-7 body heights, 1e-7 m and 1e-6 N for the lift.
"""
import json
import math
import os
import shutil
import struct
import subprocess
import sys
import tempfile

import bwslog

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
LOGS = os.path.join(HERE, "logs")
GOLDEN = os.path.join(HERE, "golden")
MODEL = os.path.join(ROOT, "engine", "estimation", "models", "default.bwsm")

# The streams replay consumes; everything else is recomputed (docs/replay.md).
INPUT_CHANNELS = {"BWS_IMU", "BWS_TRUTH", "BWS_FOOT", "BWS_TREADMILL", "BWS_LIFT_STATE", "BWS_FORCE",
                  "BWS_REQUEST", "BWS_PROTOCOL"}

SCENARIOS = [
    {
        "name": "hemi-vcha",
        "record": ["simulate", "--profile", "hemiplegic", "--severity", "III", "--paretic-side", "r",
                   "--lift", "vcha", "--support-ratio", "0.4", "--speed", "1.0", "--duration", "14",
                   "--seed", "11"],
        "replays": {"recorded": [], "resimulated": ["--resimulate"]},
    },
    {
        "name": "hemi-left-blend-protocol",
        "record": ["run", os.path.join(HERE, "blend_ramp.lua"), "--sim",
                   "--subject", os.path.join(HERE, "subject-hemi-left.json"), "--seed", "12"],
        "replays": {"recorded": [], "resimulated": ["--resimulate"]},
    },
    {
        # The first scenario's log with 40 KiB overwritten in the middle: replay
        # resynchronises, reports the byte offsets and keeps the clock.
        "name": "hemi-vcha-damaged",
        "damaged_copy_of": "hemi-vcha",
        "replays": {"recorded": []},
    },
]

TOLERANCE = {"s": 1e-9, "deg": 1e-6, "pct": 1e-6, "norm": 1e-7, "m": 1e-7, "n": 1e-6, "exact": 0.0}


def run(cmd, **kw):
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw)
    if r.returncode != 0:
        sys.exit("regression: %s failed (exit %d):\n%s%s" % (" ".join(cmd), r.returncode, r.stdout, r.stderr))
    return r


def last_line(text):
    return text.strip().splitlines()[-1]


# ---- input logs ------------------------------------------------------------

def strip_log(src, dst):
    """Copies the events of INPUT_CHANNELS byte for byte (same event numbers)."""
    with open(dst, "wb") as out:
        for ev in bwslog.read(src):
            if ev.channel in INPUT_CHANNELS:
                ch = ev.channel.encode()
                out.write(struct.pack(">IqqII", bwslog.SYNC, ev.eventnum, ev.timestamp, len(ch), len(ev.data)))
                out.write(ch)
                out.write(ev.data)


def record_logs(bws, work):
    os.makedirs(LOGS, exist_ok=True)
    for sc in SCENARIOS:
        if "record" not in sc:
            continue
        out = os.path.join(work, "record-" + sc["name"])
        folder = last_line(run([bws] + sc["record"] + ["--out", out, "--model", MODEL], cwd=ROOT).stdout)
        strip_log(os.path.join(folder, "events.lcmlog"), os.path.join(LOGS, sc["name"] + ".lcmlog"))
        with open(os.path.join(folder, "manifest.json")) as f:
            manifest = json.load(f)
        # Paths of this machine mean nothing elsewhere; replay gets --model.
        manifest.pop("model", None)
        with open(os.path.join(LOGS, sc["name"] + ".manifest.json"), "w") as f:
            json.dump(manifest, f, indent=1, sort_keys=True)
            f.write("\n")
        print("recorded %s (%d bytes)" % (sc["name"], os.path.getsize(os.path.join(LOGS, sc["name"] + ".lcmlog"))))


def session_input(sc, work):
    """A folder holding the scenario's log and manifest, as replay expects."""
    folder = os.path.join(work, "input-" + sc["name"])
    os.makedirs(folder, exist_ok=True)
    base = sc.get("damaged_copy_of", sc["name"])
    shutil.copyfile(os.path.join(LOGS, base + ".manifest.json"), os.path.join(folder, "manifest.json"))
    with open(os.path.join(LOGS, base + ".lcmlog"), "rb") as f:
        data = bytearray(f.read())
    if "damaged_copy_of" in sc:
        at = len(data) // 2
        for i in range(40960):
            data[at + i] = (0x5A ^ (i * 7)) & 0xFF
    with open(os.path.join(folder, "events.lcmlog"), "wb") as f:
        f.write(data)
    return folder


# ---- what is compared --------------------------------------------------------

def digest(session):
    """The replayed session's outputs as (key, value, unit) rows."""
    rows = []
    counts = {}
    lift_n = joints_n = 0
    last_state = None
    for ev in bwslog.read(os.path.join(session, "events.lcmlog")):
        counts[ev.channel] = counts.get(ev.channel, 0) + 1
        ch = ev.channel
        if ch not in ("BWS_GAIT_CYCLE", "BWS_COM_PREDICTION", "BWS_LIFT_CMD", "BWS_SAFETY", "BWS_JOINTS", "BWS_GAIT_EVENT"):
            continue
        m = bwslog.decode(ev.data)
        if ch == "BWS_GAIT_CYCLE":
            k = "cycle[%s%d]." % ("rl"[m.side], m.index)
            rows += [(k + "start_s", m.start_s, "s"), (k + "duration_s", m.duration_s, "s"),
                     (k + "stance_pct", m.stance_pct, "pct"), (k + "hip_rom_deg", m.hip_rom_deg, "deg"),
                     (k + "knee_rom_deg", m.knee_rom_deg, "deg"), (k + "speed_mps", m.speed_mps, "m")]
        elif ch == "BWS_GAIT_EVENT":
            rows.append(("event[%s%d.%d].t_s" % ("rl"[m.side], m.cycle_index, m.kind), m.t_s, "s"))
        elif ch == "BWS_COM_PREDICTION":
            k = "prediction[%s%d]." % ("rl"[m.side], m.cycle_index)
            rows.append((k + "duration_s", m.duration_s, "s"))
            rows += [(k + "height_norm_%d" % i, m.height_norm[i], "norm") for i in (0, 25, 50, 75, 99)]
        elif ch == "BWS_LIFT_CMD":
            if lift_n % 50 == 0:  # the 100 Hz stream every 0.5 s
                k = "lift_cmd[%d]." % m.utime
                rows += [(k + "mode", m.mode, "exact"), (k + "position_m", m.position_m, "m"),
                         (k + "force_n", m.force_n, "n"), (k + "limited", m.limited, "exact")]
            lift_n += 1
        elif ch == "BWS_SAFETY":
            if (m.state, m.cause) != last_state:
                rows.append(("safety[%d]" % m.utime, "%d/%d %s" % (m.state, m.cause, m.text), "exact"))
                last_state = (m.state, m.cause)
        elif ch == "BWS_JOINTS":
            if joints_n % 100 == 0:
                k = "joints[%d]." % m.utime
                rows += [(k + "hip_r", m.hip_deg[0][0], "deg"), (k + "hip_l", m.hip_deg[1][0], "deg"),
                         (k + "knee_r", m.knee_deg[0][0], "deg"), (k + "knee_l", m.knee_deg[1][0], "deg")]
            joints_n += 1
    rows += [("count." + ch, n, "exact") for ch, n in sorted(counts.items())]
    with open(os.path.join(session, "manifest.json")) as f:
        manifest = json.load(f)
    rows.append(("outcome", manifest["outcome"], "exact"))
    stats = manifest.get("replay_stats", {})
    for key in ("samples", "gap_samples", "invalid_sensor_samples", "dropped_imu"):
        rows.append(("replay_stats." + key, stats.get(key), "exact"))
    for i, issue in enumerate(stats.get("source_issues", [])):
        # The file name differs per run; the rest of the line is what matters.
        rows.append(("source_issue[%d]" % i, issue.split(": ", 1)[-1], "exact"))
    return rows


def replay_all(bws, work):
    result = {}
    for sc in SCENARIOS:
        folder = session_input(sc, work)
        for label, options in sc["replays"].items():
            out = os.path.join(work, "replay-%s-%s" % (sc["name"], label))
            r = run([bws, "replay", folder, "--model", MODEL, "--out", out] + options, cwd=ROOT)
            result["%s/%s" % (sc["name"], label)] = digest(last_line(r.stdout))
    return result


def same(a, b, unit):
    if isinstance(a, float) or isinstance(b, float):
        if a is None or b is None:
            return a is b
        if math.isnan(a) or math.isnan(b):
            return math.isnan(a) and math.isnan(b)
        return abs(a - b) <= TOLERANCE[unit]
    return a == b


def compare(name, rows, golden):
    """Lines describing every difference between rows and the golden rows."""
    want = {k: (v, u) for k, v, u in golden}
    have = {k: (v, u) for k, v, u in rows}
    out = []
    for k, (v, u) in want.items():
        if k not in have:
            out.append("%s: %s missing (golden %r)" % (name, k, v))
        elif not same(have[k][0], v, u):
            out.append("%s: %s = %r, golden %r (tolerance %g %s)" % (name, k, have[k][0], v, TOLERANCE[u], u))
    for k, (v, _) in have.items():
        if k not in want:
            out.append("%s: %s = %r is new (not in the golden)" % (name, k, v))
    return out


def golden_path(name):
    return os.path.join(GOLDEN, name.replace("/", ".") + ".json")


def write_golden(name, rows):
    # One row per line, so that a review of `git diff` reads like the printed differences.
    with open(golden_path(name), "w") as f:
        f.write('{"scenario": %s,\n "tolerance": %s,\n "rows": [\n' % (json.dumps(name), json.dumps(TOLERANCE)))
        f.write(",\n".join("  " + json.dumps(list(r)) for r in rows))
        f.write("\n]}\n")


def load_golden(name):
    with open(golden_path(name)) as f:
        return [tuple(r) for r in json.load(f)["rows"]]


def main(argv):
    if len(argv) < 2 or argv[0] not in ("check", "regen"):
        sys.exit("usage: regression.py check|regen BWS [--logs]")
    mode, bws = argv[0], os.path.abspath(argv[1])
    work = tempfile.mkdtemp(prefix="bws-regression-")
    try:
        if mode == "regen" and "--logs" in argv:
            record_logs(bws, work)
        results = replay_all(bws, work)
        problems = []
        for name, rows in sorted(results.items()):
            old = load_golden(name) if os.path.exists(golden_path(name)) else []
            diff = compare(name, rows, old) if old else ["%s: no golden yet" % name]
            problems += diff
            if mode == "regen":
                os.makedirs(GOLDEN, exist_ok=True)
                write_golden(name, rows)
            print("%s: %d values, %d differ from the golden" % (name, len(rows), len(diff)))
        for line in problems[:200]:
            print(line)
        if len(problems) > 200:
            print("... and %d more" % (len(problems) - 200))
        if mode == "check" and problems:
            print("regression: %d differences; if they are intended, run `tools/regen-goldens` and commit "
                  "the goldens with the change" % len(problems))
            return 1
        if mode == "regen":
            print("goldens written to %s: %d values changed; review them (git diff) before committing"
                  % (GOLDEN, len(problems)))
        return 0
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
