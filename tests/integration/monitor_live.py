#!/usr/bin/env python3
"""ctest: `bws monitor` against a live session on udpm, and proof that it is read-only.

In a private network namespace (udpm multicast on a private loopback):
 (i)   bad URL: exit 1 with one line naming the URL; empty bus: exit 3 saying
       nothing was received (LCM's own LCM_SELF_TEST does not count).
 (ii)  the monitor's sources have no publish path (no lcm_publish, no lcm::LCM).
 (iii) `bws monitor --json` watches `bws simulate --realtime --lift constant
       --live-lcm`: while the session runs, safety is normal, the lift in
       constant_force with the harness force inside the supervisor's band, all
       five IMUs healthy at 100 Hz x the session's pace (a loaded machine can
       slow a --realtime session); at the end, one gait cycle per side
       equal to the session's own CSV, a CoM prediction, and the session's
       streams flagged silent once it ended.
 (iv)  --realtime logs are not deterministic (BWS_LOOP carries wall-clock
       lateness), so the byte-identity check uses a batch session with
       --live-lcm (deterministic, as inbound_lcm_ignored.py does): the same
       seeded session with and without a monitor on its bus gives byte-identical
       events.lcmlog and csv/ files, and the monitor did see that session.
       That monitor runs under strace (where ptrace is allowed): the only
       datagram it sends is LCM's own self test (every udpm receiver sends one
       to itself when it starts listening), never a bws channel.
 (v)   the live session's log read through LCM's file:// provider: every
       event counted, exit 0 at the end of the log.
 (vi)  on a terminal (a tmux pane; skipped without tmux or lcm-logplayer): the
       table is redrawn in place while lcm-logplayer plays the live session's
       log; p pauses the view, q quits with exit 0.

usage: monitor_live.py BWS SOURCE_DIR WORKDIR [LCM_LOGPLAYER]"""
import csv
import filecmp
import glob
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time

from netns import empty_dir, fail, in_private_netns, rerun_in_private_netns, setup_loopback_multicast, skip, wait_for

URL = "udpm://239.255.76.67:7667?ttl=0"


def run(cmd, expect):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != expect:
        fail("%s exited %d (expected %d): %s%s" % (" ".join(cmd), r.returncode, expect, r.stdout[-2000:], r.stderr))
    return r


def check_exit_codes(bws):
    r = run([bws, "monitor", "--lcm-url", "bogus://x", "--for", "1"], 1)
    err = r.stderr.strip()
    if "\n" in err or not err.startswith("bws monitor: cannot open LCM 'bogus://x'") or "bogus" not in err[40:]:
        fail("malformed URL: expected one line naming the URL and the reason, got %r" % err)
    r = run([bws, "monitor", "--lcm-url", URL, "--for", "1", "--json"], 3)
    if r.stderr.strip() != "bws monitor: no message received on '%s' in 1 s" % URL:
        fail("empty bus: unexpected message %r" % r.stderr)
    last = json.loads(r.stdout.strip().splitlines()[-1])
    if last["messages"] != 0 or last["channels"]:
        fail("empty bus: the monitor counted %r" % last["channels"])
    print("exit codes: 1 for %r, 3 for an empty bus" % err)


def check_sources(source_dir):
    files = [os.path.join(source_dir, "engine/app/cmd_monitor.cpp")] + \
        sorted(glob.glob(os.path.join(source_dir, "engine/session/monitor/*.[ch]pp")))
    publish = re.compile(r"lcm_publish|lcm::LCM\b|lcm-cpp|[.>]publish\s*\(")
    for f in files:
        for n, line in enumerate(open(f), 1):
            if publish.search(line):
                fail("%s:%d: a publish path in the monitor: %s" % (f, n, line.strip()))
    if "lcm_subscribe" not in open(files[0]).read():
        fail("cmd_monitor.cpp no longer subscribes through lcm_subscribe")
    print("sources: no publish path in %d files" % len(files))


def strace_cmd(workdir):
    """strace prefix recording every send syscall of the monitor, or [] if ptrace is not allowed."""
    if shutil.which("strace") is None:
        print("note: strace not installed; the send-syscall check is skipped")
        return [], None
    trace = os.path.join(workdir, "monitor.strace")
    base = ["strace", "-f", "-qq", "-e", "trace=sendto,sendmsg,sendmmsg", "-s", "64", "-o", trace]
    for extra in (["--seccomp-bpf"], []):  # seccomp-bpf: only the traced calls stop the process
        if subprocess.run(base + extra + ["true"], capture_output=True).returncode == 0:
            return base + extra, trace
    print("note: strace cannot trace here (ptrace not permitted); the send-syscall check is skipped")
    return [], None


def check_sends(trace):
    sends = [l for l in open(trace) if re.search(r"\bsend(to|msg|mmsg)\(", l)]
    for l in sends:
        if "LCM_SELF_TEST" not in l:
            fail("the monitor sent something other than LCM's self test: %s" % l.strip())
    if len(sends) > 1:
        fail("the monitor sent %d datagrams; only LCM's one self test is expected" % len(sends))
    print("strace: the monitor sent %d datagram(s), all LCM_SELF_TEST" % len(sends))


def last_cycle_per_side(session):
    rows = list(csv.DictReader(open(os.path.join(session, "csv", "BWS_GAIT_CYCLE.csv"))))
    return {("right" if r["side"] == "0" else "left"): r for r in rows}


def check_live(bws, workdir):
    out_path = os.path.join(workdir, "monitor.jsonl")
    out = open(out_path, "w")
    mon = subprocess.Popen([bws, "monitor", "--for", "10", "--json", "--every", "0.5", "--lcm-url", URL],
                           stdout=out, stderr=subprocess.PIPE, text=True)
    wait_for(lambda: os.path.getsize(out_path) > 0, "the monitor's first refresh (it is listening)")
    sim = run([bws, "simulate", "--realtime", "--lift", "constant", "--duration", "6", "--seed", "2",
               "--live-lcm", URL, "--out", os.path.join(workdir, "live")], 0)
    session = sim.stdout.strip().splitlines()[-1]
    rc = mon.wait(timeout=60)
    out.close()
    if rc != 0:
        fail("bws monitor exited %d: %s" % (rc, mon.stderr.read()))
    views = [json.loads(l) for l in open(out_path)]
    # A refresh in the session's steady part: past the 3 s standing calibration, and at least
    # a full rate window (1 s) before the session's end at 6 s, so the rates are whole.
    live = [v for v in views if v["messages"] > 0 and 3.0 <= (v["session_clock_s"] or 0) <= 5.0]
    if not live:
        fail("no refresh of the monitor saw the running session: %s" % json.dumps(views[-1])[:800])
    v = live[-1]
    if v["silent"]:
        fail("channels flagged silent while the session ran: %r" % v["silent"])
    if v["safety"]["state"] != "normal":
        fail("safety state %r, expected normal" % v["safety"]["state"])
    if v["lift"]["mode"] != "constant_force":
        fail("lift mode %r, expected constant_force" % v["lift"]["mode"])
    lim = v["safety"]["limits"]
    f = v["force"]["force_n"]
    if not (lim["force_min_n"] <= f <= lim["force_max_n"]) or v["force"]["in_band"] is not True:
        fail("harness force %r N outside the band %r .. %r N" % (f, lim["force_min_n"], lim["force_max_n"]))
    if abs(v["lift"]["support_ratio"] - 0.2) > 1e-9:
        fail("support ratio %r, expected 0.2" % v["lift"]["support_ratio"])
    # The IMUs are 100 Hz in session time. On a loaded machine a --realtime session
    # can fall behind the wall clock, and the monitor's rates are per second of
    # receive time; so the expected rate is 100 Hz times the session's pace over
    # the same last second (session clock advance / receive time), within 10 %.
    i = views.index(v)
    before = [u for u in views[:i] if u["session_clock_s"] is not None and v["receive_time_s"] - u["receive_time_s"] >= 0.99]
    if not before:
        fail("no refresh a second before the chosen one")
    pace = (v["session_clock_s"] - before[-1]["session_clock_s"]) / (v["receive_time_s"] - before[-1]["receive_time_s"])
    want = 100.0 * pace
    for imu in v["imu"]:
        if abs(imu["rate_hz"] - want) > 0.1 * want or imu["health"] != "ok":
            fail("IMU %s: %r Hz, health %s (expected %.1f Hz = 100 Hz x session pace %.3f, and ok)"
                 % (imu["sensor"], imu["rate_hz"], imu["health"], want, pace))
    if pace < 0.5:
        fail("the realtime session ran at %.2f x real time: too slow to check rates" % pace)

    end = views[-1]
    own = last_cycle_per_side(session)
    for side in ("right", "left"):
        c = end["gait"][side]
        if c is None or side not in own:
            fail("no gait cycle for the %s side (monitor %r, session %r)" % (side, c, sorted(own)))
        if c["index"] != int(own[side]["index"]) or abs(c["duration_s"] - float(own[side]["duration_s"])) > 1e-9:
            fail("%s cycle: monitor %r vs session %r" % (side, c, own[side]["duration_s"]))
    p = end["prediction"]
    if p is None or not p["model_id"].startswith("default.bwsm@sha256:") or not (0.5 < p["duration_s"] < 2.0):
        fail("prediction: %r" % p)
    if "BWS_IMU" not in end["silent"] or end["imu"][0]["health"] != "silent":
        fail("after the session ended the monitor did not flag BWS_IMU silent: %r" % end["silent"])
    # udpm is best effort: counts may fall a little short of the log, never exceed it.
    manifest = json.load(open(os.path.join(session, "manifest.json")))
    got = {c["channel"]: c["count"] for c in end["channels"]}
    for ch, info in manifest["channels"].items():
        if got.get(ch, 0) > info["events"] or got.get(ch, 0) < 0.9 * info["events"]:
            fail("%s: the monitor received %d of the session's %d messages" % (ch, got.get(ch, 0), info["events"]))
    per_sensor = manifest["channels"]["BWS_IMU"]["events"] / 5
    for imu in end["imu"]:
        if not (0.9 * per_sensor <= imu["count"] <= per_sensor):
            fail("IMU %s: %d samples received, the session logged %d per sensor" % (imu["sensor"], imu["count"], per_sensor))
    print("live: safety %s, lift %s, force %.1f N in %.0f..%.0f N, IMUs %s Hz (session pace %.2f), "
          "cycles R %.3f s / L %.3f s, prediction %.3f s; %d of %d messages received" % (
              v["safety"]["state"], v["lift"]["mode"], f, lim["force_min_n"], lim["force_max_n"],
              "/".join("%.0f" % i["rate_hz"] for i in v["imu"]), pace, end["gait"]["right"]["duration_s"],
              end["gait"]["left"]["duration_s"], p["duration_s"], end["messages"], manifest["events"]))
    return session


BURST_URL = URL + "&recv_buf_size=4194304"
BATCH = ["simulate", "--lift", "constant", "--duration", "6", "--seed", "5", "--live-lcm", URL]


def check_byte_identical(bws, workdir):
    alone = session_folder_of(run([bws] + BATCH + ["--out", os.path.join(workdir, "alone")], 0))
    out_path = os.path.join(workdir, "watching.jsonl")
    out = open(out_path, "w")
    prefix, trace = strace_cmd(workdir)
    # Its own process group: SIGINT goes to the group, so it reaches the monitor
    # also when strace (which blocks fatal signals while it traces) is its parent.
    # A batch session publishes its 7000 messages in about a second: the monitor
    # gets a large socket buffer (a receiver-side udpm option) so that the
    # kernel keeps most of the burst while it is not scheduled.
    # LeakSanitizer cannot run under ptrace: in a -DBWS_SANITIZE=ON build the
    # traced monitor runs without leak checking (the untraced ones keep it).
    env = dict(os.environ)
    if prefix:
        env["ASAN_OPTIONS"] = (env.get("ASAN_OPTIONS", "") + ":detect_leaks=0").lstrip(":")
    mon = subprocess.Popen(prefix + [bws, "monitor", "--json", "--every", "0.2", "--lcm-url", BURST_URL], stdout=out,
                           stderr=subprocess.PIPE, text=True, start_new_session=True, env=env)
    try:
        wait_for(lambda: os.path.getsize(out_path) > 0, "the monitor's first refresh (it is listening)")
        watched = session_folder_of(run([bws] + BATCH + ["--out", os.path.join(workdir, "watched")], 0))
        time.sleep(0.5)  # the last datagrams reach the monitor
    finally:
        os.killpg(mon.pid, signal.SIGINT)
        rc = mon.wait(timeout=30)
        out.close()
    if rc != 0:
        fail("bws monitor exited %d after SIGINT: %s" % (rc, mon.stderr.read()))
    # A batch session bursts its ~7000 messages out in about a second, and udpm
    # is best effort: how many the monitor keeps depends on the load (observed
    # 1000 .. 6500). What matters here is that it was on the bus, subscribed,
    # while the session ran.
    last = json.loads(open(out_path).read().strip().splitlines()[-1])
    seen = last["messages"]
    if seen < 200 or last["session_clock_s"] is None:
        fail("the monitor saw only %d messages of the watched session: it did not watch" % seen)
    files = ["events.lcmlog"] + [os.path.join("csv", n) for n in sorted(os.listdir(os.path.join(alone, "csv")))]
    for name in files:
        if not filecmp.cmp(os.path.join(alone, name), os.path.join(watched, name), shallow=False):
            fail("%s differs between the session alone and the session with a monitor" % name)
    if trace:
        check_sends(trace)
    print("read-only: %d files byte-identical with and without a monitor (which saw %d messages)" % (len(files), seen))


def session_folder_of(result):
    return result.stdout.strip().splitlines()[-1]


def check_file_log(bws, session):
    """A log read through LCM's file:// provider: every event arrives (no bus to
    lose any), and the end of the log ends the monitor with exit 0."""
    log = os.path.abspath(os.path.join(session, "events.lcmlog"))
    r = run([bws, "monitor", "--json", "--every", "10", "--lcm-url", "file://%s?speed=8" % log], 0)
    end = json.loads(r.stdout.strip().splitlines()[-1])
    events = json.load(open(os.path.join(session, "manifest.json")))["events"]
    if end["messages"] != events or end["last_bad"] is not None:
        fail("file:// log: the monitor counted %d messages (problem %r), the log holds %d"
             % (end["messages"], end["last_bad"], events))
    print("file:// log: all %d events, exit 0 at the end of the log" % events)


def check_terminal(bws, player, session, workdir):
    """The in-place table on a real terminal (a tmux pane on a private tmux
    socket), fed by lcm-logplayer playing the live session's log; the p and q keys."""
    if shutil.which("tmux") is None or not player or not os.path.exists(player):
        print("note: tmux or lcm-logplayer missing; the terminal check is skipped")
        return
    tmux = ["tmux", "-L", "bws-monitor-test-%d" % os.getpid()]
    run(tmux + ["new-session", "-d", "-x", "120", "-y", "60",
                "%s monitor --lcm-url '%s'; echo monitor-exit=$?; sleep 60" % (bws, URL)], 0)
    try:
        def pane():
            return run(tmux + ["capture-pane", "-p"], 0).stdout

        wait_for(lambda: "[p pause, q quit]" in pane(), "the monitor's table in the tmux pane")
        play = subprocess.Popen([player, "--lcm-url=" + URL, os.path.join(session, "events.lcmlog")])
        try:
            wait_for(lambda: "LIFT      constant_force" in pane() and "pelvis" in pane(), "lcm-logplayer's session in the pane")
        finally:
            play.wait(timeout=60)
        shown = pane()
        for want in ("SAFETY    normal  cause none", "BELT      commanded 1.00 m/s", "PROTOCOL  phase", "CHANNELS"):
            if want not in shown:
                fail("the terminal view lacks %r:\n%s" % (want, shown))
        # Redrawn in place: one table, and no line carries the tail of a longer line from an earlier frame.
        if shown.count("bws monitor   session") != 1 or shown.count("HARNESS") != 1:
            fail("the table was not redrawn in place:\n%s" % shown)
        rows = [l for l in shown.splitlines() if re.match(r"^          (pelvis|thigh_r|shank_r|thigh_l|shank_l) ", l)]
        if len(rows) != 5 or not all(re.search(r"\s(ok|degraded|stale|silent|none)$", l.rstrip()) for l in rows):
            fail("IMU rows garbled in the terminal view:\n%s" % shown)
        run(tmux + ["send-keys", "p"], 0)
        wait_for(lambda: "[paused: p resumes, q quits]" in pane(), "the paused banner after the p key")
        run(tmux + ["send-keys", "q"], 0)
        wait_for(lambda: "monitor-exit=0" in pane(), "the monitor to quit on the q key with exit 0")
    finally:
        subprocess.run(tmux + ["kill-server"], capture_output=True)
    print("terminal: table redrawn in place in a tmux pane from lcm-logplayer; p paused it, q quit with 0")


def inside(bws, source_dir, workdir, player):
    setup_loopback_multicast()
    check_exit_codes(bws)
    check_sources(source_dir)
    session = check_live(bws, workdir)
    check_file_log(bws, session)
    check_byte_identical(bws, workdir)
    check_terminal(bws, player, session, workdir)
    print("PASS")
    return 0


def main():
    if len(sys.argv) not in (4, 5):
        print(__doc__)
        return 2
    bws, source_dir, workdir = sys.argv[1:4]
    player = sys.argv[4] if len(sys.argv) == 5 else ""
    if not in_private_netns():
        return rerun_in_private_netns(sys.argv)
    empty_dir(workdir)
    return inside(bws, source_dir, workdir, player)


if __name__ == "__main__":
    sys.exit(main())
