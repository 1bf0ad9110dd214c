#!/usr/bin/env python3
"""scripts/belief_geojson.py: corner coordinates against hand-computed WGS84
values, the yaw rotation, the threshold/support selection, robot paths, and
bad input."""
import json
import math
import os
import subprocess
import sys
import tempfile
import unittest

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
sys.path.insert(0, os.path.join(ROOT, "scripts"))
import belief_geojson as bg  # noqa: E402


class GeoFrameTest(unittest.TestCase):
    def test_equator_degrees(self):
        # At the equator one degree of latitude is 110574.3 m, of longitude 111319.5 m (WGS84).
        per_lat, per_lon = bg.metres_per_degree(0.0)
        self.assertAlmostEqual(per_lat, 110574.3, delta=0.5)
        self.assertAlmostEqual(per_lon, 111319.5, delta=0.5)
        # At 45 deg: 111132.0 and 78847.0 m.
        per_lat, per_lon = bg.metres_per_degree(45.0)
        self.assertAlmostEqual(per_lat, 111132.0, delta=1.0)
        self.assertAlmostEqual(per_lon, 78847.0, delta=1.0)

    def test_yaw_turns_the_grid_x_axis(self):
        east = bg.GeoFrame(45.0, 7.0, 0.0).lonlat(100.0, 0.0)
        north = bg.GeoFrame(45.0, 7.0, 90.0).lonlat(100.0, 0.0)
        per_lat, per_lon = bg.metres_per_degree(45.0)
        self.assertAlmostEqual(east[0], 7.0 + 100.0 / per_lon, places=12)
        self.assertAlmostEqual(east[1], 45.0, places=12)
        self.assertAlmostEqual(north[0], 7.0, places=12)
        self.assertAlmostEqual(north[1], 45.0 + 100.0 / per_lat, places=12)


class ConversionTest(unittest.TestCase):
    def run_tool(self, state, *extra):
        with tempfile.TemporaryDirectory() as d:
            src, out = os.path.join(d, "final_state.json"), os.path.join(d, "belief.geojson")
            with open(src, "w") as f:
                json.dump(state, f)
            rc = subprocess.call([sys.executable, os.path.join(ROOT, "scripts", "belief_geojson.py"), src, out, *extra],
                                 stderr=subprocess.DEVNULL)
            result = json.load(open(out)) if rc == 0 else None
        return rc, result

    def test_cells_and_paths(self):
        state = {"grid": {"width": 3, "height": 2, "cell_size": 10.0},
                 "mean": [0.0, 0.9, 0.1, 0.2, 0.0, 0.6], "variance": [0.1] * 6, "support": [1, 5],
                 "robots": [{"id": 0, "start_cell": 0, "actions": [{"cell": 4}, {"cell": 2}]},
                            {"id": 1, "start_cell": 3, "actions": []}]}
        rc, gj = self.run_tool(state, "--origin", "0,0,0")
        self.assertEqual(rc, 0)
        cells = [f for f in gj["features"] if f["properties"]["kind"] == "cell"]
        self.assertEqual([f["properties"]["cell"] for f in cells], [1, 5])
        per_lat, per_lon = bg.metres_per_degree(0.0)
        ring = cells[0]["geometry"]["coordinates"][0]  # cell 1 = x 1, y 0: [10, 20] x [0, 10] m
        expected = [(10, 0), (20, 0), (20, 10), (10, 10), (10, 0)]
        for (lon, lat), (x, y) in zip(ring, expected):
            self.assertAlmostEqual(lon, x / per_lon, places=12)
            self.assertAlmostEqual(lat, y / per_lat, places=12)
        self.assertAlmostEqual(cells[1]["properties"]["mean"], 0.6)
        paths = [f for f in gj["features"] if f["properties"]["kind"] == "path"]
        self.assertEqual(len(paths), 1, "a robot that sensed nothing has no path")
        self.assertEqual(len(paths[0]["geometry"]["coordinates"]), 3)
        self.assertAlmostEqual(paths[0]["geometry"]["coordinates"][1][0], 15.0 / per_lon, places=12)  # cell 4 centre
        rc, gj = self.run_tool(state, "--origin", "0,0", "--threshold", "0.15")
        self.assertEqual([f["properties"]["cell"] for f in gj["features"] if f["properties"]["kind"] == "cell"],
                         [1, 3, 5])

    def test_bad_input(self):
        state = {"grid": {"width": 3, "height": 2, "cell_size": 10.0}, "mean": [0.0] * 5}
        self.assertEqual(self.run_tool(state, "--origin", "0,0")[0], 2, "5 means on 6 cells")
        ok = {"grid": {"width": 1, "height": 1, "cell_size": 1.0}, "mean": [1.0]}
        self.assertEqual(self.run_tool(ok, "--origin", "95,0")[0], 2, "latitude out of range")
        self.assertEqual(self.run_tool(ok, "--origin", "north")[0], 2)
        self.assertEqual(self.run_tool({"robots": []}, "--origin", "0,0")[0], 2, "no grid")


if __name__ == "__main__":
    unittest.main()
