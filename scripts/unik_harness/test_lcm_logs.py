#!/usr/bin/env python3
"""unik_harness.lcm_logs against logs written here with upstream's
lcm.EventLog and the build's generated types: the keys, cells and times
come back exactly, other channels and operator observations are told
apart, and a measurement of another version or fingerprint is refused by
name. (The field tests read the C++ estimators' durable logs with it.)"""
import os
import struct
import sys
import tempfile
import unittest
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from unik_harness import lcm_logs  # noqa: E402

lcm, unik_lcm = lcm_logs._import()


def measurement(robot, epoch, sequence, cell, rows=3):
    m = unik_lcm.measurement_t()
    m.version = unik_lcm.measurement_t.VERSION
    m.mission_id = bytes(range(16))
    m.robot_id, m.boot_epoch, m.sequence = robot, epoch, sequence
    m.sender_utime = 1_700_000_000_000_000 + sequence
    m.action_cell, m.action_heading = cell, 2
    m.num_rows = rows
    m.cells = list(range(cell, cell + rows))
    m.y = [0.5] * rows
    m.ranges = [1.0 + i for i in range(rows)]
    m.signature = bytes(64)
    m.num_receivers = 0
    m.receivers = []
    m.tag = bytes(32)
    return m


class LcmLogs(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.path = Path(self.tmp.name) / "log.lcmlog"

    def tearDown(self):
        self.tmp.cleanup()

    def write(self, events):
        log = lcm.EventLog(str(self.path), "w", overwrite=True)
        for channel, utime, data in events:
            log.write_event(utime, channel, data)
        log.close()

    def test_keys_cells_and_times_come_back_exactly(self):
        # Cell 300 of a robot with one receiver MAC: the field the old hand
        # parser read at a fixed offset, which version 3 had moved.
        ms = [measurement(0, 77, 0, 12), measurement(1, 88, 0, 300), measurement(0, 77, 1, 13),
              measurement(2, lcm_logs.OPERATOR_BOOT_EPOCH, 5, 40, rows=1)]
        mac = unik_lcm.receiver_mac_t()
        mac.robot_id, mac.mac = 2, bytes(16)
        ms[1].num_receivers, ms[1].receivers = 1, [mac]
        self.write([("ROBOT_1_MEAS", 1000 + i, m.encode()) for i, m in enumerate(ms)] +
                   [("UNIK_TEAM_HEARTBEAT", 2000, b"not a measurement")])
        self.assertEqual(lcm_logs.measurement_keys(self.path), [(0, 77, 0), (1, 88, 0), (0, 77, 1)])
        self.assertEqual(lcm_logs.measurement_keys(self.path, operator=True), [(2, 1, 5)])
        self.assertEqual(lcm_logs.own_measurements(self.path, 0), [(1000, 12), (1002, 13)])
        self.assertEqual(lcm_logs.own_measurements(self.path, 1), [(1001, 300)])
        self.assertEqual(lcm_logs.channels(self.path, "UNIK_TEAM_"), ["UNIK_TEAM_HEARTBEAT"])

    def test_another_version_is_refused_by_name(self):
        old = measurement(0, 77, 0, 12)
        old.version = unik_lcm.measurement_t.VERSION - 1
        self.write([("ROBOT_0_MEAS", 1, old.encode())])
        with self.assertRaisesRegex(lcm_logs.LogError, r"version 3, this build reads 4"):
            lcm_logs.measurement_keys(self.path)

    def test_visibility_comes_back_and_a_version_3_payload_is_refused_by_name(self):
        seen = measurement(0, 77, 0, 12)
        seen.num_visibility, seen.visibility = 3, [1.0, 0.0, 0.1 + 0.2]
        self.write([("ROBOT_0_MEAS", 1, seen.encode())])
        [(_, _, back)] = list(lcm_logs.measurements(self.path))
        self.assertEqual(list(back.visibility), [1.0, 0.0, 0.1 + 0.2])
        # Version 3's layout: no num_visibility after the ranges, its own
        # fingerprint (lcm-gen of the type before issue 21).
        body = measurement(0, 77, 0, 12).encode()
        rows = 3
        cut = 8 + 1 + 16 + 2 + 8 + 8 + 8 + 2 + 4 + 1 + 2 + rows * (4 + 8 + 8)
        v3 = struct.pack(">q", -888930261606929058) + body[8:cut] + body[cut + 2:]
        self.write([("ROBOT_0_MEAS", 1, v3)])
        with self.assertRaisesRegex(lcm_logs.LogError, r"event 0 on ROBOT_0_MEAS is not a "
                                                       r"unik_lcm.measurement_t of this build"):
            lcm_logs.measurement_keys(self.path)

    def test_another_fingerprint_or_truncated_payload_is_refused_by_name(self):
        good = measurement(0, 77, 0, 12).encode()
        for data in (bytes(8) + good[8:], good[:30]):
            with self.subTest(length=len(data)):
                self.write([("UNIK_TEAM_MEAS", 1, data)])
                with self.assertRaisesRegex(lcm_logs.LogError, r"event 0 on UNIK_TEAM_MEAS is not a "
                                                               r"unik_lcm.measurement_t of this build"):
                    lcm_logs.measurement_keys(self.path)

    def test_a_team_log_counts_what_it_cannot_read_and_keeps_the_rest(self):
        good = measurement(1, 88, 4, 300)
        self.write([("UNIK_TEAM_MEAS", 1, b"garbage from an adversary"), ("UNIK_TEAM_MEAS", 2, good.encode())])
        refused = []
        self.assertEqual(lcm_logs.measurement_keys(self.path, refused=refused), [(1, 88, 4)])
        self.assertEqual(len(refused), 1)
        self.assertIn("event 0 on UNIK_TEAM_MEAS", refused[0])

    def test_an_absent_or_empty_log_holds_nothing(self):
        self.assertEqual(lcm_logs.measurement_keys(self.path), [])
        self.path.write_bytes(b"")
        self.assertEqual(lcm_logs.measurement_keys(self.path), [])


if __name__ == "__main__":
    unittest.main()
