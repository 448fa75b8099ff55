"""Helpers for ctest scripts that need udpm multicast: each script re-runs
itself inside a private network namespace (so multicast stays on a private
loopback), sets up the route LCM needs, and reports pass / fail / skip with
ctest's conventions (exit 0 / 1 / 77)."""
import os
import shutil
import subprocess
import sys
import time

SKIP = 77


def skip(reason):
    print("SKIP: " + reason)
    sys.exit(SKIP)


def fail(reason):
    print("FAIL: " + reason)
    sys.exit(1)


def empty_dir(path):
    """Creates `path`, or empties it of what an earlier run left."""
    os.makedirs(path, exist_ok=True)
    for entry in os.listdir(path):
        full = os.path.join(path, entry)
        if os.path.isdir(full) and not os.path.islink(full):
            shutil.rmtree(full)
        else:
            os.remove(full)


def in_private_netns():
    return os.environ.get("BWS_IN_NETNS") == "1"


def rerun_in_private_netns(argv):
    """Re-runs the calling script inside a new network namespace; returns its exit code."""
    if shutil.which("unshare") is None:
        skip("unshare(1) not found")
    probe = subprocess.run(["unshare", "-n", "true"], capture_output=True, text=True)
    if probe.returncode != 0:
        skip("cannot create a network namespace (needs root): " + probe.stderr.strip())
    env = dict(os.environ, BWS_IN_NETNS="1")
    return subprocess.run(["unshare", "-n", sys.executable] + argv, env=env).returncode


def setup_loopback_multicast():
    for cmd in (["ip", "link", "set", "lo", "up"],
                ["ip", "link", "set", "lo", "multicast", "on"],
                ["ip", "route", "add", "224.0.0.0/4", "dev", "lo"]):
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode != 0:
            skip("cannot set up loopback multicast (%s): %s" % (" ".join(cmd), r.stderr.strip()))


def wait_for(pred, what, limit_s=20.0):
    """Polls pred; generous limit so a slow machine only fails if truly stuck."""
    deadline = time.monotonic() + limit_s
    while time.monotonic() < deadline:
        if pred():
            return
        time.sleep(0.05)
    fail("timed out waiting for " + what)
