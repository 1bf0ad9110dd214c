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
import types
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


class UtmOriginTest(unittest.TestCase):
    """--utm through unik_geo (unik_core's projection; its golden values are in
    test/core/test_geo.cpp): GeographicLib's GeoConvert(1) manual gives
    33.3 44.4 as 38n 444140.54 3684706.36."""

    def setUp(self):
        if not os.access(bg.unik_geo_path(), os.X_OK):
            if os.environ.get("CI") == "true":
                self.fail(f"unik_geo is not built at {bg.unik_geo_path()}")
            self.skipTest("unik_geo is not built")

    def run_tool(self, *extra):
        state = {"grid": {"width": 2, "height": 1, "cell_size": 100.0}, "mean": [1.0, 0.0]}
        with tempfile.TemporaryDirectory() as d:
            src, out = os.path.join(d, "final_state.json"), os.path.join(d, "belief.geojson")
            with open(src, "w") as f:
                json.dump(state, f)
            run = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "belief_geojson.py"), src, out, *extra],
                                 capture_output=True, text=True)
            if run.returncode != 0:
                return run.returncode, run.stderr, None
            with open(out) as f:
                return run.returncode, run.stderr, json.load(f)

    def test_corner_at_the_reference_point_and_the_x_axis_along_grid_east(self):
        rc, err, gj = self.run_tool("--utm", "38N,444140.54,3684706.36")
        self.assertEqual(rc, 0, err)
        ring = gj["features"][0]["geometry"]["coordinates"][0]
        self.assertAlmostEqual(ring[0][0], 44.4, delta=1e-7)
        self.assertAlmostEqual(ring[0][1], 33.3, delta=1e-7)
        # x runs along UTM grid east. West of the central meridian (45 E) grid north
        # lies west of true north (convergence -0.33 deg), so grid east points that
        # much north of true east: the corner (100, 0) m is at true yaw -convergence.
        per_lat, per_lon = bg.metres_per_degree(33.3)
        east, north = (ring[1][0] - ring[0][0]) * per_lon, (ring[1][1] - ring[0][1]) * per_lat
        self.assertAlmostEqual(math.hypot(east, north), 100.0, delta=0.01)
        convergence = math.atan(math.tan(math.radians(-0.6)) * math.sin(math.radians(33.3)))
        self.assertAlmostEqual(math.atan2(north, east), -convergence, delta=1e-5)

    def test_bad_utm_is_named(self):
        for bad, word in [("38X,444140,3684706", "N or S"), ("61N,444140,3684706", "zone"),
                          ("38N,east,3684706", "easting"), ("38S,444140,5000", "southern")]:
            rc, err, _ = self.run_tool("--utm", bad)
            self.assertEqual(rc, 2, bad)
            self.assertIn(word, err, bad)
        rc, err, _ = self.run_tool("--utm", "38N,444140.54,3684706.36", "--origin", "0,0")
        self.assertEqual(rc, 2, "--utm and --origin together")


class BeliefMessageTest(unittest.TestCase):
    """A live Belief's fields as the tool reads them (no master needed)."""

    def belief(self, **change):
        fields = dict(grid=types.SimpleNamespace(width=3, height=2, cell_size=10.0), mean=[0.0, 0.9, 0, 0, 0, 0.6],
                      variance=[0.1] * 6, support=[1, 5])
        fields.update(change)
        return types.SimpleNamespace(**fields)

    def test_fields_become_the_cells(self):
        width, height, size, mean, variance, support, robots = bg.from_belief_message(self.belief())
        self.assertEqual((width, height, size, support, robots), (3, 2, 10.0, {1, 5}, []))
        gj = bg.to_geojson(width, height, size, mean, variance, support, robots, bg.GeoFrame(0.0, 0.0, 0.0), 0.5)
        self.assertEqual([f["properties"]["cell"] for f in gj["features"]], [1, 5])

    def test_inconsistent_messages_are_named(self):
        with self.assertRaisesRegex(ValueError, "not a grid"):
            bg.from_belief_message(self.belief(grid=types.SimpleNamespace(width=0, height=2, cell_size=10.0)))
        with self.assertRaisesRegex(ValueError, "6 means but 2 variances"):
            bg.from_belief_message(self.belief(variance=[0.1, 0.1]))
        with self.assertRaisesRegex(ValueError, "support has a cell off"):
            bg.from_belief_message(self.belief(support=[6]))


if __name__ == "__main__":
    unittest.main()
