"""Unit tests of tools/python/bwslog on logs built byte by byte here.

Run by ctest with PYTHONPATH=<src>/tools/python:<build>/python. The byte layout
is written out independently of the reader (from the LCM log format spec) so a
reader bug cannot hide behind a shared helper."""
import os
import struct
import tempfile
import unittest

import bws
import bwslog


def record(eventnum, ts, channel, data):
    ch = channel.encode()
    return struct.pack(">IqqII", 0xEDA1DA01, eventnum, ts, len(ch), len(data)) + ch + data


def gait_event(utime, side, kind, t_s, index):
    m = bws.gait_event_t()
    m.utime, m.side, m.kind, m.t_s, m.cycle_index = utime, side, kind, t_s, index
    return m.encode()


class ReaderTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.path = os.path.join(self.tmp.name, "t.lcmlog")

    def tearDown(self):
        self.tmp.cleanup()

    def write(self, blob):
        with open(self.path, "wb") as f:
            f.write(blob)

    def test_events_and_decoding(self):
        recs = [record(i, 10000 * i, "BWS_GAIT_EVENT", gait_event(10000 * i, i % 2, 2, 0.01 * i, i))
                for i in range(5)]
        self.write(b"".join(recs))
        reader = bwslog.LogReader(self.path)
        evs = list(reader)
        self.assertEqual(reader.skipped, [])
        self.assertEqual([e.eventnum for e in evs], [0, 1, 2, 3, 4])
        self.assertEqual([e.timestamp for e in evs], [0, 10000, 20000, 30000, 40000])
        self.assertEqual(evs[1].offset, len(recs[0]))
        m = bwslog.decode(evs[3].data)
        self.assertIsInstance(m, bws.gait_event_t)
        self.assertEqual((m.utime, m.side, m.kind, m.t_s, m.cycle_index), (30000, 1, 2, 0.03, 3))
        self.assertEqual(bwslog.flatten(m)[:2], [("utime_us", 30000), ("side", 1)])

    def test_boolean_arrays_are_lists(self):
        m = bws.foot_contact_t()
        m.utime, m.heel_n, m.forefoot_n = 5, [1.5, 2.5], [3.0, 4.0]
        m.heel_contact, m.forefoot_contact, m.stance = [True, False], [False, True], [True, True]
        d = bwslog.decode(m.encode())
        self.assertEqual(d.heel_contact, [True, False])
        self.assertEqual(bwslog.flatten(d)[-2:], [("stance_0", True), ("stance_1", True)])

    def test_resync_after_garbage_reports_offset(self):
        a = record(0, 1, "BWS_GAIT_EVENT", gait_event(1, 0, 0, 0.0, 0))
        b = record(1, 2, "BWS_GAIT_EVENT", gait_event(2, 0, 1, 0.5, 0))
        garbage = b"\x00\x11garbage!\xff" * 3
        self.write(a + garbage + b)
        reader = bwslog.LogReader(self.path)
        evs = list(reader)
        self.assertEqual([e.eventnum for e in evs], [0, 1])
        self.assertEqual(evs[1].offset, len(a) + len(garbage))
        self.assertEqual(len(reader.skipped), 1)
        self.assertEqual(reader.skipped[0].offset, len(a))
        self.assertEqual(reader.skipped[0].length, len(garbage))
        self.assertIn("bad sync word", reader.skipped[0].reason)

    def test_corrupt_length_and_truncated_tail(self):
        a = record(0, 1, "BWS_GAIT_EVENT", gait_event(1, 0, 0, 0.0, 0))
        b = bytearray(record(1, 2, "BWS_GAIT_EVENT", gait_event(2, 0, 1, 0.5, 0)))
        c = record(2, 3, "BWS_GAIT_EVENT", gait_event(3, 1, 1, 0.7, 4))
        struct.pack_into(">I", b, 24, len(b) - 28 + 3)  # data length 3 too long: swallows c's sync
        tail = c[:30]                                     # a crash mid-write
        self.write(a + bytes(b) + c + tail)
        reader = bwslog.LogReader(self.path)
        evs = list(reader)
        self.assertEqual([e.eventnum for e in evs], [0, 2])
        self.assertEqual([s.offset for s in reader.skipped], [len(a), len(a) + len(b) + len(c)])
        self.assertIn("does not end at a sync word", reader.skipped[0].reason)
        self.assertIn("truncated event", reader.skipped[1].reason)
        self.assertEqual(reader.skipped[1].length, 30)

    def test_unknown_fingerprint(self):
        with self.assertRaisesRegex(ValueError, "unknown message fingerprint 0102030405060708"):
            bwslog.decode(b"\x01\x02\x03\x04\x05\x06\x07\x08rest")

    def test_generated_python_needs_no_lcm_module(self):
        import sys
        self.assertNotIn("lcm", sys.modules)


if __name__ == "__main__":
    unittest.main()
