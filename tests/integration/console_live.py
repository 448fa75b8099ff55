#!/usr/bin/env python3
"""ctest: `bws console` against a live `bws simulate --realtime --console` session.

 (i)   no socket: exit 1 with one line naming the path.
 (ii)  the session prints its socket path; the folder is 0700, the socket 0600.
 (iii) a second client while one is connected: exit 1, "console busy", naming the path.
 (iv)  `printf 'bws.lift.set_support_ratio(0.3)\\n' | bws console SESSION`: the reply
       "0.3<TAB>false" (granted, not clipped), exit 0; a 300 kB line is refused by
       the client, which stays connected, and a reply holding a NUL keeps its text.
 (v)   on a terminal (a tmux pane; skipped without tmux): the prompt, tab completion
       from the API description, a reply, quit; the history file is 0600 and holds
       the command.
 (vi)  after the session: BWS_CONSOLE holds the command and its reply, BWS_REQUEST
       the requested r = 0.3, and the socket file is gone.

usage: console_live.py BWS WORKDIR"""
import os
import shutil
import socket
import stat
import subprocess
import sys
import time

import bwslog
from netns import empty_dir, fail, wait_for

COMMAND = "bws.lift.set_support_ratio(0.3)"


def mode(path):
    return stat.S_IMODE(os.lstat(path).st_mode)


def console(bws, target, stdin_text, env):
    return subprocess.run([bws, "console", target], input=stdin_text, capture_output=True, text=True, env=env,
                          timeout=60)


def check_no_socket(bws, work, env):
    missing = os.path.join(work, "nothing-here")
    r = console(bws, missing, "", env)
    want = "bws console: no console socket at %s (is the session running with --console?)" % missing
    if r.returncode != 1 or r.stderr.strip() != want:
        fail("no socket: expected exit 1 and %r, got %d %r" % (want, r.returncode, r.stderr))


def start_session(bws, work, env):
    out = os.path.join(work, "sessions")
    proc = subprocess.Popen([bws, "simulate", "--realtime", "--console", "--lift", "constant", "--duration", "12",
                             "--no-estimation", "--out", out], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env=env)
    line = proc.stdout.readline().strip()
    if not line.startswith("console: "):
        proc.kill()
        fail("the session's first line should name the socket, got %r (stderr %r)" % (line, proc.stderr.read()))
    path = line[len("console: "):].split(" ")[0]
    wait_for(lambda: os.path.exists(path), "the console socket " + path)
    return proc, path


def connect_unix(path):
    """Connects as bws console does: a path too long for a socket address
    (107 bytes) is reached through its directory, /proc/self/fd/N/NAME."""
    sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    if len(path.encode()) < 108:
        sock.connect(path)
        return sock
    dir_fd = os.open(os.path.dirname(path), os.O_PATH | os.O_DIRECTORY)
    try:
        sock.connect("/proc/self/fd/%d/%s" % (dir_fd, os.path.basename(path)))
    finally:
        os.close(dir_fd)
    return sock


def check_busy(bws, path, env):
    holder = connect_unix(path)
    hello = holder.recv(4096).decode()
    if not hello.startswith("hello bws-console 1 "):
        fail("hello line: %r" % hello)
    r = console(bws, path, "", env)
    want = "bws console: %s: console busy: another client is connected to %s (one console at a time)" % (path, path)
    holder.close()
    if r.returncode != 1 or r.stderr.strip() != want:
        fail("busy: expected exit 1 and %r, got %d %r" % (want, r.returncode, r.stderr))


def check_command(bws, session_dir, env):
    # The previous client's close is seen at the session's next poll (10 ms).
    for _ in range(50):
        r = console(bws, session_dir, COMMAND + "\n", env)
        if "console busy" not in r.stderr:
            break
        time.sleep(0.05)
    if r.returncode != 0 or r.stdout != "0.3\tfalse\n":
        fail("piped command: expected exit 0 and '0.3\\tfalse', got %d %r %r" % (r.returncode, r.stdout, r.stderr))


def check_long_line(bws, session_dir, env):
    # A line the session would drop the connection over is refused by the
    # client, which stays connected; the text after a NUL in a reply is kept.
    for _ in range(50):
        r = console(bws, session_dir, "x" * 300000 + "\nreturn 'a\\0b'\n", env)
        if "console busy" not in r.stderr:
            break
        time.sleep(0.05)
    want = "bws console: a line of 300000 bytes is longer than a console line may be (262144 bytes on the wire); not sent"
    if r.returncode != 0 or r.stdout != "a\\x00b\n" or want not in r.stderr:
        fail("long line: expected exit 0, 'a\\x00b' and %r, got %d %r %r" % (want, r.returncode, r.stdout, r.stderr[:300]))


def check_terminal(bws, path, work, env):
    tmux = shutil.which("tmux")
    if not tmux:
        print("tmux not found: terminal check skipped")
        return
    name = "bws-console-%d" % os.getpid()
    sock = ["-L", name]
    cmd = "env HOME=%s %s console %s" % (work, bws, path)
    subprocess.run([tmux] + sock + ["new-session", "-d", "-s", name, "-x", "160", "-y", "30", cmd], check=True, env=env)

    def pane():
        return subprocess.run([tmux] + sock + ["capture-pane", "-p", "-t", name], capture_output=True, text=True).stdout

    try:
        # capture-pane drops trailing blanks: the prompt reads "bws>".
        wait_for(lambda: any(l.startswith("bws>") for l in pane().splitlines()), "the console prompt")
        subprocess.run([tmux] + sock + ["send-keys", "-t", name, "bws.lift.ga", "Tab"], check=True)
        wait_for(lambda: "bws.lift.gains" in pane(), "tab completion of bws.lift.ga")
        subprocess.run([tmux] + sock + ["send-keys", "-t", name, "()", "Enter"], check=True)
        wait_for(lambda: "admittance_bandwidth = 55.0" in pane(), "the reply to bws.lift.gains()")
        subprocess.run([tmux] + sock + ["send-keys", "-t", name, "quit", "Enter"], check=True)
        history = os.path.join(work, ".bws_console_history")
        # libedit's history file escapes blanks (vis(3)); the command has none.
        wait_for(lambda: os.path.exists(history) and "bws.lift.gains()" in open(history).read(), "the history file")
        if mode(history) != 0o600:
            fail("history file mode %o, expected 600" % mode(history))
    except SystemExit:
        print(pane())
        raise
    finally:
        subprocess.run([tmux] + sock + ["kill-server"], capture_output=True)


def check_log(session_dir, path):
    kinds = {}
    requested = False
    for ev in bwslog.read(os.path.join(session_dir, "events.lcmlog")):
        if ev.channel == "BWS_CONSOLE":
            m = bwslog.decode(ev.data)
            kinds.setdefault(m.kind, []).append(m.text)
        elif ev.channel == "BWS_REQUEST":
            requested |= abs(bwslog.decode(ev.data).support_ratio - 0.3) < 1e-12
    if COMMAND not in kinds.get(2, []):  # KIND_COMMAND
        fail("BWS_CONSOLE has no COMMAND %r: %r" % (COMMAND, kinds))
    if "0.3\tfalse" not in kinds.get(3, []):  # KIND_REPLY
        fail("BWS_CONSOLE has no REPLY '0.3\\tfalse': %r" % kinds)
    if not kinds.get(0):  # KIND_CONNECT
        fail("BWS_CONSOLE has no CONNECT: %r" % kinds)
    if not requested:
        fail("BWS_REQUEST never asked for r = 0.3")
    if os.path.exists(path):
        fail("the socket %s outlived its session" % path)


def main():
    if len(sys.argv) != 3:
        print(__doc__)
        return 2
    bws, work = sys.argv[1], sys.argv[2]
    empty_dir(work)
    env = dict(os.environ, HOME=work)
    check_no_socket(bws, work, env)
    proc, path = start_session(bws, work, env)
    session_dir = os.path.dirname(path)
    try:
        if mode(session_dir) != 0o700 or mode(path) != 0o600:
            fail("modes: folder %o (expected 700), socket %o (expected 600)" % (mode(session_dir), mode(path)))
        check_busy(bws, path, env)
        check_command(bws, session_dir, env)
        check_long_line(bws, session_dir, env)
        check_terminal(bws, path, work, env)
    except SystemExit:
        proc.kill()
        raise
    _, err = proc.communicate(timeout=120)
    if proc.returncode != 0:
        fail("the session exited %d: %s" % (proc.returncode, err))
    check_log(session_dir, path)
    print("PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main())
