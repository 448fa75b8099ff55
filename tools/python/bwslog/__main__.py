"""python3 -m bwslog LOG [--channel NAME] [--events]

Prints a per-channel summary of an LCM log (counts, first/last timestamp) and
any corrupt regions skipped; with --events, one line per event, decoded
fields included. Put <build>/python on PYTHONPATH to decode bws types."""
import argparse
import sys

from . import LogReader, decode, flatten


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python3 -m bwslog", description=__doc__.split("\n")[0])
    ap.add_argument("log")
    ap.add_argument("--channel", help="only this channel")
    ap.add_argument("--events", action="store_true", help="print every event")
    args = ap.parse_args(argv)
    reader = LogReader(args.log)
    stats = {}
    try:
        for ev in reader:
            if args.channel and ev.channel != args.channel:
                continue
            s = stats.setdefault(ev.channel, [0, ev.timestamp, ev.timestamp])
            s[0] += 1
            s[2] = ev.timestamp
            if args.events:
                try:
                    fields = " ".join("%s=%s" % kv for kv in flatten(decode(ev.data)))
                except (ValueError, ImportError) as e:
                    fields = "(%s)" % e
                print("%d %d %s %s" % (ev.eventnum, ev.timestamp, ev.channel, fields))
    except OSError as e:
        print("bwslog: %s" % e, file=sys.stderr)
        return 1
    for ch in sorted(stats):
        n, t0, t1 = stats[ch]
        print("%-20s %8d events  utime %d .. %d" % (ch, n, t0, t1))
    for sk in reader.skipped:
        print("skipped %d bytes at offset %d: %s" % (sk.length, sk.offset, sk.reason))
    return 0


if __name__ == "__main__":
    sys.exit(main())
