#!/usr/bin/env python3
"""ctest: the bwslog reader against a log written by the REAL lcm-logger.

In a private network namespace (so the multicast traffic stays on a private
loopback), start lcm-logger on udpm, publish every bws message type from the
C++ publisher (generated types), stop the logger, decode the log with bwslog
and compare every field with what the publisher says it sent.

usage: lcm_logger_roundtrip.py PUBLISHER LCM_LOGGER WORKDIR
Exit 0 pass, 1 fail, 77 skip (namespaces or lcm-logger unavailable), with the
reason printed."""
import csv
import math
import os
import signal
import subprocess
import sys

from netns import fail, in_private_netns, rerun_in_private_netns, setup_loopback_multicast, skip, wait_for

URL = "udpm://239.255.76.67:7667?ttl=0"
ROUNDS = 3


def channel_count():
    """Channels declared in engine/msgs/*.lcm (one `// @channel` line each)."""
    msgs = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "engine", "msgs")
    n = 0
    for name in os.listdir(msgs):
        if name.endswith(".lcm"):
            with open(os.path.join(msgs, name)) as f:
                n += sum(line.strip().startswith("// @channel") for line in f)
    return n


def same(value, cell):
    if isinstance(value, bool):
        return cell == ("1" if value else "0")
    if isinstance(value, int):
        return cell == str(value)
    if isinstance(value, float):
        x = float(cell)
        return (math.isnan(x) and math.isnan(value)) or x == value
    return cell == value


def inside(publisher, logger, workdir):
    import bwslog  # PYTHONPATH holds tools/python and <build>/python

    setup_loopback_multicast()
    os.makedirs(workdir, exist_ok=True)
    log = os.path.join(workdir, "logger.lcmlog")
    expected_path = os.path.join(workdir, "expected.txt")
    for p in (log, expected_path):
        if os.path.exists(p):
            os.remove(p)
    proc = subprocess.Popen([logger, "-q", "-f", "--flush-interval=20", "--lcm-url=" + URL, log])
    try:
        def logger_has_data():
            if proc.poll() is not None:
                fail("lcm-logger exited early with code %d" % proc.returncode)
            subprocess.run([publisher, URL, "--warmup"], check=True)
            return os.path.exists(log) and os.path.getsize(log) > 0
        wait_for(logger_has_data, "lcm-logger to record a warm-up message")

        subprocess.run([publisher, URL, str(ROUNDS), expected_path], check=True)
        expected = []
        headers = {}
        with open(expected_path, newline="") as f:
            text = f.read()
        for line in text.splitlines(keepends=True):
            channel, row = line.split("\t", 1)
            cells = next(csv.reader([row]))
            if channel.startswith("#"):
                headers[channel[1:]] = cells
            else:
                expected.append((channel, cells))
        per_round = channel_count()
        if len(expected) != per_round * ROUNDS:
            fail("publisher reported %d messages, expected %d" % (len(expected), per_round * ROUNDS))

        def all_logged():
            # lcm-logger flushes only when an event arrives after its flush
            # interval, so each poll sends a warm-up message to push the rest out.
            subprocess.run([publisher, URL, "--warmup"], check=True)
            return sum(e.channel != "BWS_WARMUP" for e in bwslog.read(log)) >= len(expected)
        wait_for(all_logged, "all messages in the log")
    finally:
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=30)

    reader = bwslog.LogReader(log)
    events = [e for e in reader if e.channel != "BWS_WARMUP"]
    if reader.skipped:
        fail("reader skipped bytes in an lcm-logger log: %r" % reader.skipped)
    if len(events) != len(expected):
        fail("log holds %d bws events, publisher sent %d" % (len(events), len(expected)))
    nums = [e.eventnum for e in reader]  # fresh pass, warm-ups included
    if nums != list(range(len(nums))):
        fail("event numbers are not 0..N-1: %r" % nums[:10])
    checked = 0
    for ev, (channel, cells) in zip(events, expected):
        if ev.channel != channel:
            fail("event %d on %s, expected %s" % (ev.eventnum, ev.channel, channel))
        fields = bwslog.flatten(bwslog.decode(ev.data))
        names = [n for n, _ in fields]
        if names != headers[channel]:
            fail("%s: decoded columns %r differ from the C++ CSV header %r"
                 % (channel, names[:5], headers[channel][:5]))
        for (name, value), cell in zip(fields, cells):
            if not same(value, cell):
                fail("%s event %d field %s: decoded %r, sent %r" % (channel, ev.eventnum, name, value, cell))
            checked += 1
    print("PASS: %d events, %d field values match (lcm-logger -> bwslog)" % (len(events), checked))
    return 0


def main():
    if len(sys.argv) != 4:
        print(__doc__)
        return 2
    publisher, logger, workdir = sys.argv[1:]
    if not logger or not os.path.exists(logger):
        skip("lcm-logger not installed (Debian package liblcm-bin)")
    if not in_private_netns():
        return rerun_in_private_netns(sys.argv)
    return inside(publisher, logger, workdir)


if __name__ == "__main__":
    sys.exit(main())
