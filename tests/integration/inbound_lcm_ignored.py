#!/usr/bin/env python3
"""ctest: inbound LCM never commands the lift (DESIGN.md §6).

In a private network namespace, run the same seeded lift session twice with
live LCM publishing on udpm: once on a quiet bus, once while another process
floods the same bus with every bws message type -- BWS_LIFT_CMD, BWS_SAFETY,
BWS_PROTOCOL, BWS_COM_PREDICTION, ... A real lcm-logger on the bus proves the
flood and the session's own messages both travelled. The two session logs and
CSV files must be byte-identical: nothing that arrives over LCM reaches the
lift, the supervisor or the capture.

usage: inbound_lcm_ignored.py BWS PUBLISHER LCM_LOGGER WORKDIR"""
import filecmp
import glob
import os
import signal
import subprocess
import sys

from netns import empty_dir, fail, in_private_netns, rerun_in_private_netns, setup_loopback_multicast, skip, wait_for

URL = "udpm://239.255.76.67:7667?ttl=0"
SESSION = ["simulate", "--lift", "vcha", "--profile", "hemiplegic", "--duration", "8", "--seed", "5"]


def run_session(bws, out):
    r = subprocess.run([bws] + SESSION + ["--live-lcm", URL, "--out", out], capture_output=True, text=True)
    if r.returncode != 0:
        fail("bws simulate exited %d: %s" % (r.returncode, r.stderr.strip()))
    folders = glob.glob(os.path.join(out, "*"))
    if len(folders) != 1:
        fail("expected one session folder in %s, found %r" % (out, folders))
    return folders[0]


def inside(bws, publisher, logger, workdir):
    import bwslog  # PYTHONPATH holds tools/python

    setup_loopback_multicast()
    quiet = run_session(bws, os.path.join(workdir, "quiet"))

    log = os.path.join(workdir, "bus.lcmlog")
    rec = subprocess.Popen([logger, "-q", "-f", "--flush-interval=20", "--lcm-url=" + URL, log])
    flood = subprocess.Popen(["sh", "-c", 'while :; do "$0" "$1" 50 /dev/null || exit 1; done', publisher, URL])
    try:
        def logger_has_flood():
            return os.path.exists(log) and os.path.getsize(log) > 0
        wait_for(logger_has_flood, "lcm-logger to record the flood")
        flooded = run_session(bws, os.path.join(workdir, "flooded"))
    finally:
        flood.terminate()
        flood.wait(timeout=30)
        subprocess.run([publisher, URL, "--warmup"])  # pushes the logger's last flush out
        rec.send_signal(signal.SIGINT)
        rec.wait(timeout=30)

    # Both kinds of traffic were on the bus while the session ran. The flood's
    # messages are the generated test pattern (utime = 1000 k + 1); the session's
    # run on its 1 ms clock (utime a multiple of 1000). udpm drops datagrams when
    # the logger's socket buffer fills, so how many arrive varies from run to run:
    # the test needs some of each, and flood messages inside the session's window.
    flood_t, session_t = [], []
    for e in bwslog.read(log):
        if e.channel == "BWS_WARMUP":
            continue
        utime = bwslog.decode(e.data).utime
        if utime % 1000 == 1:
            flood_t.append(e.timestamp)
        elif e.channel == "BWS_LIFT_CMD":
            session_t.append(e.timestamp)
    if len(flood_t) < 10 or len(session_t) < 10:
        fail("the logger recorded %d flood messages and %d BWS_LIFT_CMD of the session; "
             "the test did not exercise anything" % (len(flood_t), len(session_t)))
    during = sum(1 for t in flood_t if session_t[0] <= t <= session_t[-1])
    if during == 0:
        fail("no flood message arrived between the session's first and last BWS_LIFT_CMD")

    files = ["events.lcmlog"] + [os.path.join("csv", n) for n in sorted(os.listdir(os.path.join(quiet, "csv")))]
    for name in files:
        a, b = os.path.join(quiet, name), os.path.join(flooded, name)
        if not os.path.exists(b):
            fail("%s exists in the quiet session only" % name)
        if not filecmp.cmp(a, b, shallow=False):
            fail("%s differs between the quiet and the flooded session" % name)
    extra = set(os.listdir(os.path.join(flooded, "csv"))) - set(os.listdir(os.path.join(quiet, "csv")))
    if extra:
        fail("the flooded session captured extra channels: %r" % sorted(extra))
    print("PASS: %d files identical with and without a flood on the bus (%d flood messages recorded, "
          "%d while the session published)" % (len(files), len(flood_t), during))
    return 0


def main():
    if len(sys.argv) != 5:
        print(__doc__)
        return 2
    bws, publisher, logger, workdir = sys.argv[1:]
    if not logger or not os.path.exists(logger):
        skip("lcm-logger not installed (Debian package liblcm-bin)")
    if not in_private_netns():
        return rerun_in_private_netns(sys.argv)
    empty_dir(workdir)
    return inside(bws, publisher, logger, workdir)


if __name__ == "__main__":
    sys.exit(main())
