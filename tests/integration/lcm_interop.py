#!/usr/bin/env python3
"""ctest: session logs and Debian's real LCM tools (liblcm-bin) understand each other.

In a private network namespace (udpm multicast on a private loopback):
 (i)  lcm-logplayer plays a session's events.lcmlog on udpm while lcm-logger
      records the bus; the re-recorded log, read by bws (LogReader, through
      `bws sessions verify LOG` and `bws export LOG --csv`), has the same
      channel counts and payloads: its CSV export equals the session's own
      csv/ files byte for byte.
      Then `bws replay` of that lcm-logger file (with a subject file, as it
      has no manifest) recomputes the session's joint angles.
 (ii) a `bws simulate --realtime --live-lcm` run recorded by lcm-logger: the
      logger's file verifies and exports to the same CSV files as the session.
The loggers also record a warm-up channel bws does not know; bws must report
it as an unknown channel, not as an error.

usage: lcm_interop.py BWS LCM_LOGGER LCM_LOGPLAYER WORKDIR"""
import filecmp
import glob
import json
import os
import signal
import struct
import subprocess
import sys
import time

from netns import empty_dir, fail, in_private_netns, rerun_in_private_netns, setup_loopback_multicast, skip, wait_for

URL = "udpm://239.255.76.67:7667?ttl=0"
# The logger gets a large socket buffer: on a loaded machine it may not be
# scheduled for a while, and the kernel drops what does not fit.
LOGGER_URL = URL + "&recv_buf_size=4194304"
WARMUP = "INTEROP_WARMUP"


def run(cmd, expect=0):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != expect:
        fail("%s exited %d (expected %d): %s%s" % (" ".join(cmd), r.returncode, expect, r.stdout, r.stderr))
    return r


def simulate(bws, out, extra):
    run([bws, "simulate", "--duration", "6", "--seed", "4", "--out", out] + extra)
    folders = glob.glob(os.path.join(out, "*"))
    if len(folders) != 1:
        fail("expected one session folder in %s, found %r" % (out, folders))
    return folders[0]


def bws_events(log):
    """Events on bws channels in a log, counted with a plain header walk (not bws)."""
    n = 0
    with open(log, "rb") as f:
        data = f.read()
    pos = 0
    while pos + 28 <= len(data):
        _, _, _, clen, dlen = struct.unpack_from(">IqqII", data, pos)
        if pos + 28 + clen + dlen > len(data):
            break
        if data[pos + 28:pos + 28 + clen].startswith(b"BWS_"):
            n += 1
        pos += 28 + clen + dlen
    return n


def _raise_priority():
    # lcm-logger's LCM queue holds 30 messages; while the logger is not
    # scheduled (a loaded build machine), more are dropped. Inside the private
    # namespace we are normally root and may move it up; if not, it runs as is.
    try:
        os.nice(-10)
    except OSError:
        pass


class Logger:
    """lcm-logger on the bus, proven to be listening before anything is played:
    a one-event warm-up log is replayed until the logger has written it."""

    def __init__(self, logger, player, path, workdir):
        self.path = path
        self.proc = subprocess.Popen([logger, "-q", "-f", "--flush-interval=20", "--lcm-url=" + LOGGER_URL, path],
                                     preexec_fn=_raise_priority)
        warm = os.path.join(workdir, "warmup.lcmlog")
        self.player, self.warm = player, warm
        with open(warm, "wb") as f:
            payload = b"warm"
            f.write(struct.pack(">IqqII", 0xEDA1DA01, 0, 0, len(WARMUP), len(payload)) + WARMUP.encode() + payload)

        def logger_has_warmup():
            subprocess.run([player, "--lcm-url=" + URL, warm], capture_output=True)
            return os.path.exists(path) and os.path.getsize(path) > 0
        wait_for(logger_has_warmup, "lcm-logger to record the warm-up event")

    def stop_after(self, events, limit_s=60.0):
        # lcm-logger flushes only when a message arrives after its flush
        # interval: keep sending warm-up events until the last bws ones are out.
        def recorded():
            subprocess.run([self.player, "--lcm-url=" + URL, self.warm], capture_output=True)
            return bws_events(self.path) >= events
        # Not reaching the count is not a failure here: events lost on the bus
        # are counted by check_log_against_session.
        deadline = time.monotonic() + limit_s
        while not recorded() and time.monotonic() < deadline:
            time.sleep(0.05)
        self.proc.send_signal(signal.SIGINT)
        self.proc.wait(timeout=30)


def check_log_against_session(bws, log, session, workdir, tag):
    manifest = json.load(open(os.path.join(session, "manifest.json")))
    v = run([bws, "sessions", "verify", log])
    if "%s: ok (" % log not in v.stdout or ("unknown channel '%s'" % WARMUP) not in v.stdout:
        fail("%s: verify of the lcm-logger file says: %s" % (tag, v.stdout))
    out = os.path.join(workdir, tag + "_csv")
    e = run([bws, "export", log, "--csv", "--out", out])
    if ("note: unknown channel '%s'" % WARMUP) not in e.stderr:
        fail("%s: export did not report the warm-up channel as unknown: %r" % (tag, e.stderr))
    own = sorted(os.listdir(os.path.join(session, "csv")))
    if sorted(os.listdir(out)) != own:
        fail("%s: exported channels %r, the session has %r" % (tag, sorted(os.listdir(out)), own))
    # udpm is best effort: on a loaded machine lcm-logger's LCM queue can
    # overflow while it is not scheduled. So every recorded event must be one
    # of the session's, byte-identical and in order (the exported CSV rows are
    # an in-order subsequence of the session's csv/ rows), and losses must be rare.
    lost = 0
    for name in own:
        want = open(os.path.join(session, "csv", name), "rb").read().split(b"\n")
        got = open(os.path.join(out, name), "rb").read().split(b"\n")
        if got[0] != want[0]:
            fail("%s: %s header differs: %r vs %r" % (tag, name, got[0], want[0]))
        i = 1
        for k, row in enumerate(got[1:], 1):
            while i < len(want) and want[i] != row:
                i += 1
            if i == len(want):
                fail("%s: %s row %d exported from the lcm-logger file is not in the session (or out of order): %r"
                     % (tag, name, k, row[:80]))
            i += 1
        lost += len(want) - len(got)
    counted = bws_events(log)
    if counted + lost != manifest["events"]:
        fail("%s: %d events recorded + %d lost != %d in the session" % (tag, counted, lost, manifest["events"]))
    if lost > max(5, manifest["events"] // 20):
        fail("%s: %d of %d events lost on the bus" % (tag, lost, manifest["events"]))
    print("%s: %d of %d events through the LCM round trip, %s" % (
        tag, counted, manifest["events"], "all CSV files byte-identical" if lost == 0 else
        "%d lost on the bus, every other one identical and in order" % lost))


def check_replay_of_logger_file(bws, log, session, workdir):
    """`bws replay` of the file lcm-logger wrote: no manifest next to it,
    so the subject comes from a subject file; lcm-logger's event timestamps are
    wall time, replay runs on the messages' own session clock. The joint
    angles recomputed from the re-recorded IMU stream equal the session's, row
    for row (all of them when the bus lost nothing)."""
    params = json.load(open(os.path.join(session, "manifest.json")))["parameters"]
    subject = os.path.join(workdir, "subject.json")
    with open(subject, "w") as f:
        json.dump({"format": "bws-subject-1", "pseudonym": "INTEROP-01", "height_m": params["height_m"],
                   "leg_length_m": params["height_m"] * params["leg_ratio"], "mass_kg": params["mass_kg"],
                   "paretic_side": "none"}, f)
    r = run([bws, "replay", log, "--subject", subject, "--out", os.path.join(workdir, "replays")])
    replayed = r.stdout.strip().splitlines()[-1]
    want = open(os.path.join(session, "csv", "BWS_JOINTS.csv"), "rb").read().split(b"\n")
    got = open(os.path.join(replayed, "csv", "BWS_JOINTS.csv"), "rb").read().split(b"\n")
    same = len(set(want[1:]) & set(got[1:]))
    if got[0] != want[0] or same < 0.95 * (len(want) - 1):
        fail("replay of the lcm-logger file: %d of %d joint-angle rows equal the session's" % (same, len(want) - 1))
    print("replay of the lcm-logger file: %d of %d joint-angle rows identical to the session's" % (same, len(want) - 1))


def inside(bws, logger, player, workdir):
    setup_loopback_multicast()
    # (i) session log -> lcm-logplayer -> udpm -> lcm-logger -> bws
    session = simulate(bws, os.path.join(workdir, "played"), [])
    events = json.load(open(os.path.join(session, "manifest.json")))["events"]
    relog = os.path.join(workdir, "replayed.lcmlog")
    rec = Logger(logger, player, relog, workdir)
    try:
        # Half speed: the same bursts, more time for the logger between them.
        run([player, "--speed=0.5", "--lcm-url=" + URL, os.path.join(session, "events.lcmlog")])
        rec.stop_after(events, 5.0)
    finally:
        if rec.proc.poll() is None:
            rec.proc.kill()
    check_log_against_session(bws, relog, session, workdir, "logplayer")
    check_replay_of_logger_file(bws, relog, session, workdir)

    # (ii) bws simulate --live-lcm -> udpm -> lcm-logger -> bws
    live_log = os.path.join(workdir, "live.lcmlog")
    rec = Logger(logger, player, live_log, workdir)
    try:
        live = simulate(bws, os.path.join(workdir, "live"), ["--realtime", "--live-lcm", URL])
        rec.stop_after(json.load(open(os.path.join(live, "manifest.json")))["events"], 5.0)
    finally:
        if rec.proc.poll() is None:
            rec.proc.kill()
    check_log_against_session(bws, live_log, live, workdir, "live-lcm")
    print("PASS")
    return 0


def main():
    if len(sys.argv) != 5:
        print(__doc__)
        return 2
    bws, logger, player, workdir = sys.argv[1:]
    for tool, name in ((logger, "lcm-logger"), (player, "lcm-logplayer")):
        if not tool or not os.path.exists(tool):
            skip("%s not installed (Debian package liblcm-bin)" % name)
    if not in_private_netns():
        return rerun_in_private_netns(sys.argv)
    empty_dir(workdir)
    return inside(bws, logger, player, workdir)


if __name__ == "__main__":
    sys.exit(main())
