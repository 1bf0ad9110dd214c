#!/usr/bin/env python3
"""ground_station.launch as a person sees it, against a running 3-robot field
test (scripts/field_test --ground-station, ROS backend, network namespaces):
the ground station runs in the field test's extra namespace
(scripts/ground_station_view; robots on the real-robot path: executive +
simulated base)
with RViz on Xvfb and unik_status in a tmux pane. Robot 2 is killed early,
so the station must draw it greyed. Checks the screenshot's pixels (the heat
map's colour ramp covers the grid's square; robots 0 and 1 in their colours;
robot 2's colour absent), that RViz logged no error, and that the board
shows every robot and its state. About 40 s.

test_ground_station.py [unittest args]"""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts"))
import unik_netns  # noqa: E402

GRID_CELLS = 16      # 16x16 cells of 15 m: 240 m, the view ground_station.rviz centres
VIEW_SCALE = 3.1     # [px/m] of ground_station.rviz
# ground_station_view shoots once the board shows robot 2 STALE and the others ok
# (robot 2 dies at about 8-16 s on an idle machine, is stale 3 s later);
# this bounds the wait, at about 5x the idle time.
EVENT_WAIT_S = 100
# The real-robot path (executive + sim base per robot: mission states idle,
# driving, sensing), free-running; robot 2 is killed after it integrated 3
# teammate measurements.
FIELD_ARGS = ["--executive", "--measurements", "12", "--kill-after", "3"]
VIEW_LEFT_PX = 360   # RViz's 3D view starts right of this (the Displays dock's icons are coloured too)
# RViz's Map display links its palette shader with this message on Mesa
# (llvmpipe under Xvfb) and then draws the map correctly (the heat map's
# pixels are asserted below): the one ERROR line allowed.
MESA_PALETTE_SHADER = "rviz/glsl120/indexed_8bit_image.vert"


def read_rgb(path):
    """The image as an int array (height, width, 3), through ImageMagick."""
    size = subprocess.run(["identify", "-format", "%w %h", str(path)], stdout=subprocess.PIPE, text=True,
                          check=True).stdout.split()
    width, height = int(size[0]), int(size[1])
    raw = subprocess.run(["convert", str(path), "-depth", "8", "rgb:-"], stdout=subprocess.PIPE, check=True).stdout
    return np.frombuffer(raw, np.uint8).reshape(height, width, 3).astype(int)


def classify(img):
    """Pixel counts by colour in RViz's 3D view (right of the Displays dock,
    at most 340 px wide in ground_station.rviz's 1400 px window), and the
    bounding box of the heat map's ramp pixels in screen coordinates."""
    left = VIEW_LEFT_PX
    img = img[:, left:, :]
    r, g, b = img[:, :, 0], img[:, :, 1], img[:, :, 2]
    # RViz's costmap ramp (values 1..98: red up, blue down, no green) at
    # alpha 0.85 over the grey background.
    ramp = (g < 30) & (r + b > 170)
    ys, xs = np.nonzero(ramp)
    box = [int(xs.min()) + left, int(ys.min()), int(xs.max()) + left, int(ys.max())] if len(xs) else [0, 0, -1, -1]
    return {
        "ramp": int(ramp.sum()), "box": box,
        "robot0": int(((g > 170) & (b > 170) & (r < 80)).sum()),                  # (0.0, 0.85, 0.95)
        "robot1": int(((r > 170) & (g > 60) & (g < 170) & (b < 70)).sum()),        # (1.0, 0.5, 0.05)
        "robot2": int(((g > 110) & (r < 100) & (b < 100) & (g > r + 50)).sum()),   # (0.17, 0.8, 0.17)
    }


class GroundStationView(unittest.TestCase):
    def setUp(self):
        problem = unik_netns.check_privileges()
        for tool in ("Xvfb", "import", "tmux", "rviz"):
            if not problem and shutil.which(tool) is None:
                problem = f"{tool} is not installed (scripts/setup installs xvfb, imagemagick, tmux, rviz)"
        if problem:
            if os.environ.get("CI") == "true":
                self.fail(f"the ground station test cannot run under CI: {problem}")
            self.skipTest(problem)
        self.tmp = tempfile.TemporaryDirectory(prefix="unik_gs_")
        self.out = Path(self.tmp.name)
        self.keep = os.environ.get("UNIK_GS_KEEP")  # a folder: the run's files are copied there

    def tearDown(self):
        if hasattr(self, "tmp"):
            if self.keep:
                shutil.copytree(self.out, self.keep, dirs_exist_ok=True, ignore=shutil.ignore_patterns("*.sock"))
            self.tmp.cleanup()

    def test_rviz_and_status_board_show_the_team(self):
        gs = self.out / "station"
        # The newcomer's one command (README): the field test with its ground
        # station; the screenshot once the board shows robot 2 STALE and the
        # others ok. The run waits for the station, --settle bounds it.
        proc = subprocess.run([str(ROOT / "scripts" / "field_test"), "--robots", "3", "--grid", "16x16",
                               "--targets", "3", *FIELD_ARGS, "--settle", str(EVENT_WAIT_S), "--kill-robot", "2",
                               "--ground-station", "--screenshot", str(gs / "screenshot.png"),
                               "--allow-unconverged", "--out", str(self.out)],
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                              timeout=EVENT_WAIT_S + 200)
        field_output = proc.stdout[-3000:]
        launch = (gs / "launch.txt").read_text(errors="replace") if (gs / "launch.txt").exists() else ""
        self.assertTrue((gs / "screenshot.png").exists(),
                        f"no screenshot\n{field_output}\n--- ground station ---\n{launch[-3000:]}")

        # RViz and our nodes logged no error, and RViz did open our config.
        errors = [line for line in launch.splitlines()
                  if ("ERROR" in line or "FATAL" in line) and MESA_PALETTE_SHADER not in line]
        self.assertEqual(errors, [], launch[-3000:])

        img = read_rgb(gs / "screenshot.png")
        self.assertEqual(img.shape, (900, 1400, 3))
        c = classify(img)
        # The heat map: ramp pixels fill most of the grid's square (side
        # 240 m x 3.1 px/m = 744 px; markers on top cover some of it).
        side = GRID_CELLS * 15.0 * VIEW_SCALE
        box_w, box_h = c["box"][2] - c["box"][0] + 1, c["box"][3] - c["box"][1] + 1
        self.assertAlmostEqual(box_w / side, 1.0, delta=0.05, msg=c)
        self.assertAlmostEqual(box_h / side, 1.0, delta=0.05, msg=c)
        self.assertGreater(c["ramp"], 0.6 * side * side, c)
        # Robots 0 and 1 (alive) in their colours; robot 2 (killed, stale) greyed.
        self.assertGreater(c["robot0"], 100, c)
        self.assertGreater(c["robot1"], 100, c)
        self.assertLess(c["robot2"], 20, c)

        # The status board in the tmux pane: every robot, its state, robot 2 stale.
        board = (gs / "board.txt").read_text()
        # States from the robots' heartbeats (version 3): their executives'.
        for robot in range(3):
            self.assertRegex(board, rf"(?m)^{robot} +(idle|driving|sensing|done) ", board)
        self.assertRegex(board, r"(?m)^2 .*STALE$", board)
        self.assertRegex(board, r"(?m)^[01] .* ok$", board)
        self.assertIn("team belief (occupancy", board)  # the robots' default method

        # The station's bridge held its observer key (in the field test's
        # roster): it checked the robots by its receiver MAC, never by a signature.
        stats = json.loads((gs / "bridge.json").read_text())
        self.assertGreater(stats["verified_by_receiver_mac"], 0, stats)
        self.assertEqual(stats["verified_by_signature"], 0, stats)
        self.assertIn("observer 1 of the roster", launch)


if __name__ == "__main__":
    unittest.main()
