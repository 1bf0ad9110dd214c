#!/usr/bin/python3
"""scripts/belief_geojson.py --topic against a live unik_search/Belief
(rostest belief_geojson_live.test): the first Belief, the latest after
--duration, and a topic nobody publishes (a clear error, exit status 2)."""
import json
import os
import subprocess
import sys
import tempfile
import threading
import time
import unittest

import rospy
import rostest
from unik_search.msg import Belief, MissionState, SensingAction

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")


def belief(mean, support):
    msg = Belief()
    msg.header.stamp = rospy.Time.now()
    msg.header.frame_id = "map"
    msg.robot_id = -1
    msg.method = "unik"
    msg.grid.width, msg.grid.height, msg.grid.cell_size = 3, 2, 10.0
    msg.mean, msg.variance, msg.support = mean, [0.1] * 6, support
    return msg


def run_tool(*args):
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "belief.geojson")
        run = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "belief_geojson.py"), out, *args],
                             capture_output=True, text=True, timeout=60)
        if run.returncode != 0:
            return run.returncode, run.stderr, None
        with open(out) as f:
            return run.returncode, run.stderr, json.load(f)


def cells(gj):
    return [f["properties"]["cell"] for f in gj["features"] if f["properties"]["kind"] == "cell"]


class LiveBelief(unittest.TestCase):
    def test_first_then_latest(self):
        pub = rospy.Publisher("/team/belief", Belief, queue_size=10, latch=True)
        pub.publish(belief([0.0, 0.9, 0.0, 0.0, 0.0, 0.6], [1, 5]))
        rc, err, gj = run_tool("--topic", "/team/belief", "--origin", "0,0", "--timeout", "20")
        self.assertEqual(rc, 0, err)
        self.assertEqual(cells(gj), [1, 5])
        ring = gj["features"][0]["geometry"]["coordinates"][0]  # cell 1: x [10, 20] m from (0, 0)
        self.assertGreater(ring[1][0], ring[0][0])
        self.assertEqual(ring[0][1], 0.0)
        # A newer Belief arrives while the tool listens for 2 s: it writes that one.
        later = threading.Timer(1.0, lambda: pub.publish(belief([0.0, 0.0, 0.8, 0.0, 0.0, 0.0], [2])))
        later.start()
        started = time.monotonic()
        rc, err, gj = run_tool("--topic", "/team/belief", "--duration", "2", "--origin", "0,0")
        later.join()
        self.assertEqual(rc, 0, err)
        self.assertGreaterEqual(time.monotonic() - started, 2.0)
        self.assertEqual(cells(gj), [2])

    def test_paths_from_the_executives_mission_states(self):
        belief_pub = rospy.Publisher("/paths/belief", Belief, queue_size=1, latch=True)
        state_pub = rospy.Publisher("/robot_4/mission_state", MissionState, queue_size=1, latch=True)
        state = MissionState()
        state.robot_id = 4
        state.sensed = [SensingAction(cell=c) for c in (0, 4, 5)]
        state_pub.publish(state)
        belief_pub.publish(belief([0.0, 0.9, 0.0, 0.0, 0.0, 0.0], [1]))
        rc, err, gj = run_tool("--topic", "/paths/belief", "--paths", "/robot_4/mission_state,/robot_9/mission_state",
                               "--origin", "0,0")
        self.assertEqual(rc, 0, err)
        self.assertIn("no MissionState on /robot_9/mission_state", err)
        paths = [f for f in gj["features"] if f["properties"]["kind"] == "path"]
        self.assertEqual(len(paths), 1)
        self.assertEqual(paths[0]["properties"]["robot"], 4)
        self.assertEqual(paths[0]["properties"]["actions"], 3)
        coords = paths[0]["geometry"]["coordinates"]  # cell centres (5, 5), (15, 15), (25, 15) m
        self.assertLess(coords[0][0], coords[1][0])
        self.assertLess(coords[0][1], coords[1][1])
        self.assertAlmostEqual(coords[1][1], coords[2][1], places=12)

    def test_a_topic_nobody_publishes_is_named(self):
        rc, err, _ = run_tool("--topic", "/nobody/belief", "--timeout", "1", "--origin", "0,0")
        self.assertEqual(rc, 2)
        self.assertIn("no Belief on /nobody/belief within 1 s", err)


if __name__ == "__main__":
    rospy.init_node("belief_geojson_live_test")
    rostest.rosrun("unik_search", "belief_geojson_live", LiveBelief, sys.argv)
