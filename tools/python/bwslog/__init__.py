"""bwslog: read LCM event logs (events.lcmlog) in pure Python, stdlib only.

Debian ships no Python LCM module, so this package reads the log format
itself and decodes messages with the lcm-gen Python types of package `bws`
(generated into <build>/python; they import only `struct` and `io`, not `lcm`).

Log format (LCM event log, all integers big-endian), one record per event:
    uint32 sync word 0xEDA1DA01
    int64  event number
    int64  timestamp [us]   (bws: the session clock utime)
    int32  channel length
    int32  data length
    channel bytes, then data bytes
After corruption the reader scans forward to the next sync word and reports
the byte offset and length it skipped.

    import sys; sys.path[:0] = ["tools/python", "build/python"]
    import bwslog
    for ev in bwslog.read("sessions/<id>/events.lcmlog"):
        msg = bwslog.decode(ev.data)          # a bws.<type> instance
        print(ev.timestamp, ev.channel, type(msg).__name__)
"""
import collections
import importlib
import struct

__all__ = ["SYNC", "Event", "Skip", "LogReader", "read", "decode", "flatten"]

SYNC = 0xEDA1DA01
_SYNC_BYTES = struct.pack(">I", SYNC)
_HEADER = struct.Struct(">IqqII")  # sync, eventnum, timestamp, channel len, data len
# Bounds beyond which a header is treated as corrupt rather than believed:
# LCM channel names are at most 63 bytes; one message is far below 256 MiB.
MAX_CHANNEL = 255
MAX_DATA = 256 * 1024 * 1024

Event = collections.namedtuple("Event", "offset eventnum timestamp channel data")
Event.__doc__ = "One log event; offset is the byte position of its sync word."
Skip = collections.namedtuple("Skip", "offset length reason")
Skip.__doc__ = "Bytes the reader skipped: [offset, offset+length), and why."


class LogReader:
    """Iterates the events of one log file. After iteration, `skipped` lists
    every corrupt region as a Skip(offset, length, reason)."""

    def __init__(self, path):
        self.path = path
        self.skipped = []

    def __iter__(self):
        with open(self.path, "rb") as f:
            data = f.read()
        pos = 0
        n = len(data)
        while pos < n:
            reason = None
            if n - pos < _HEADER.size:
                reason = "truncated event header"
            else:
                sync, eventnum, ts, clen, dlen = _HEADER.unpack_from(data, pos)
                if sync != SYNC:
                    reason = "bad sync word 0x%08X" % sync
                elif clen == 0 or clen > MAX_CHANNEL or dlen > MAX_DATA:
                    reason = "implausible lengths (channel %d, data %d)" % (clen, dlen)
                elif pos + _HEADER.size + clen + dlen > n:
                    reason = "truncated event (needs %d bytes, %d left)" % (
                        _HEADER.size + clen + dlen, n - pos)
                else:
                    # A corrupt length can still look plausible. If the event
                    # does not end at a sync word but a sync word lies inside
                    # it, the length swallowed the next event: resync there.
                    # (Garbage after an intact event is skipped by the next pass.)
                    end = pos + _HEADER.size + clen + dlen
                    if data[end:end + 4] != _SYNC_BYTES[:min(4, n - end)] and \
                            data.find(_SYNC_BYTES, pos + 4, end) >= 0:
                        reason = "event does not end at a sync word (length corrupt?)"
            if reason is None:
                start = pos + _HEADER.size
                channel = data[start:start + clen].decode("utf-8", "replace")
                payload = data[start + clen:start + clen + dlen]
                yield Event(pos, eventnum, ts, channel, payload)
                pos = start + clen + dlen
                continue
            # Resync: the next sync word after this position (or end of file).
            nxt = data.find(_SYNC_BYTES, pos + 1)
            end = n if nxt < 0 else nxt
            self.skipped.append(Skip(pos, end - pos, reason))
            pos = end


def read(path):
    """Events of the log at path (see LogReader for corruption reports)."""
    return iter(LogReader(path))


_TYPES = None


def _types():
    """Fingerprint -> class for every generated type in package `bws`."""
    global _TYPES
    if _TYPES is None:
        pkg = importlib.import_module("bws")
        table = {}
        for name in dir(pkg):
            cls = getattr(pkg, name)
            if isinstance(cls, type) and hasattr(cls, "_get_packed_fingerprint"):
                table[cls._get_packed_fingerprint()] = cls
        _TYPES = table
    return _TYPES


def decode(data):
    """Decodes one message by its 8-byte type fingerprint, so no channel table is
    needed. Raises ValueError for an unknown fingerprint. Lazy `map` objects that
    lcm-gen 1.3.1 emits for boolean arrays are made into lists."""
    cls = _types().get(bytes(data[:8]))
    if cls is None:
        raise ValueError("unknown message fingerprint %s (not a bws type, or stale build)"
                         % bytes(data[:8]).hex())
    msg = cls.decode(bytes(data))
    for slot in cls.__slots__:
        setattr(msg, slot, _materialise(getattr(msg, slot)))
    return msg


def _materialise(v):
    if isinstance(v, (list, tuple, map)):
        return [_materialise(x) for x in v]
    return v


def flatten(msg):
    """[(column, value)] as the CSV files capture writes them: fields in .lcm
    order, arrays row-major as name_i / name_i_j, utime as utime_us (its
    unit in the name, as every other field has it)."""
    out = []

    def walk(name, v):
        if isinstance(v, (list, tuple)):
            for i, x in enumerate(v):
                walk("%s_%d" % (name, i), x)
        else:
            out.append((name, v))

    for slot in type(msg).__slots__:
        walk("utime_us" if slot == "utime" else slot, getattr(msg, slot))
    return out
