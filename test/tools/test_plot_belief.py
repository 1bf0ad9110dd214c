#!/usr/bin/env python3
"""scripts/plot_belief.py: the legend says what every marker means, blocked and
unreachable cells are drawn where they are, each robot's path is thin with its
last moves bold, and bad input is refused with the flag or file named."""
import importlib.util
import json
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path
from unittest import mock

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "scripts" / "plot_belief.py"
spec = importlib.util.spec_from_file_location("plot_belief", SCRIPT)
plot_belief = importlib.util.module_from_spec(spec)
spec.loader.exec_module(plot_belief)

WIDTH = HEIGHT = 6


def state(actions_per_robot=9):
    return {"grid": {"width": WIDTH, "height": HEIGHT, "cell_size": 2.0}, "method": "occupancy",
            "mean": [0.1] * (WIDTH * HEIGHT), "support": [7], "targets": [7, 20], "recovered": False,
            "measurements": 2 * actions_per_robot,
            "robots": [{"id": r, "start_cell": r, "actions": [
                {"sequence": k, "cell": (r + 3 * k) % (WIDTH * HEIGHT), "heading": k % 4, "fov": [(r + 3 * k) % 36]}
                for k in range(actions_per_robot)]} for r in range(2)]}


class PlotBelief(unittest.TestCase):
    def setUp(self):
        self.dir = Path(tempfile.mkdtemp())
        (self.dir / "final_state.json").write_text(json.dumps(state()))
        (self.dir / "summary.json").write_text(json.dumps({"unreachable_cells": [14, 3]}))

    def draw(self, *flags):
        """Runs main() in process and returns the figure it saved."""
        saved = {}

        def capture(fig, path, **_):
            saved["fig"] = fig
            Path(path).write_bytes(b"png")
        argv = ["plot_belief.py", str(self.dir / "final_state.json"), str(self.dir / "belief.png"), *flags]
        with mock.patch.object(sys, "argv", argv), \
                mock.patch.object(plot_belief.plt.Figure, "savefig", capture):
            self.assertEqual(plot_belief.main(), 0)
        return saved["fig"]

    def test_legend_names_every_marker(self):
        ax = self.draw("--blocked", "3,30").axes[0]
        labels = [t.get_text() for t in ax.get_legend().get_texts()]
        for key in ["start", "end (last action)", "last 5 moves", "last field of view", "true target",
                    "estimated support", "blocked", "unreachable (reported)", "robot_0", "robot_1"]:
            self.assertIn(key, labels)

    def test_blocked_and_unreachable_cells_are_drawn_at_their_cells(self):
        ax = self.draw("--blocked", "3,30").axes[0]
        hatched = {(p.get_x(), p.get_y()): p.get_hatch() for p in ax.patches
                   if p.get_hatch() and p.get_width() == 1}
        # blocked: cells 3 (x 3, y 0) and 30 (x 0, y 5); unreachable 14 (x 2, y 2); cell 3 is both: blocked wins.
        self.assertEqual(hatched, {(3, 0): "xx", (0, 5): "xx", (2, 2): "//"})

    def test_paths_thin_with_the_last_moves_bold(self):
        ax = self.draw("--bold-last", "3").axes[0]
        paths = [line for line in ax.lines if line.get_linestyle() == "-" and len(line.get_xdata()) > 1]
        thin = [line for line in paths if line.get_linewidth() < 1.0]
        bold = [line for line in paths if line.get_linewidth() > 2.0]
        self.assertEqual(len(thin), 2)  # one per robot: start + 9 actions
        self.assertTrue(all(len(line.get_xdata()) == 10 for line in thin))
        self.assertEqual(len(bold), 2)
        self.assertTrue(all(len(line.get_xdata()) == 4 for line in bold))  # the last 3 moves: 4 points

    def test_writes_a_png(self):
        out = self.dir / "real.png"
        proc = subprocess.run([sys.executable, str(SCRIPT), str(self.dir / "final_state.json"), str(out),
                               "--blocked", "3"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        self.assertEqual(proc.returncode, 0, proc.stdout)
        self.assertEqual(out.read_bytes()[:8], b"\x89PNG\r\n\x1a\n")

    def test_bad_input_is_named(self):
        cases = [(["--blocked", "3,x"], 2, "--blocked"), (["--bold-last", "-1"], 2, "--bold-last"),
                 (["--summary", str(self.dir / "missing.json")], 1, "missing.json")]
        for flags, rc, named in cases:
            with self.subTest(flags=flags):
                proc = subprocess.run([sys.executable, str(SCRIPT), str(self.dir / "final_state.json"),
                                       str(self.dir / "x.png"), *flags], stdout=subprocess.PIPE,
                                      stderr=subprocess.STDOUT, text=True)
                self.assertEqual(proc.returncode, rc, proc.stdout)
                self.assertIn(named, proc.stdout)
        (self.dir / "broken.json").write_text("{")
        proc = subprocess.run([sys.executable, str(SCRIPT), str(self.dir / "broken.json"), str(self.dir / "y.png")],
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        self.assertEqual(proc.returncode, 1)
        self.assertIn("broken.json", proc.stdout)


if __name__ == "__main__":
    unittest.main()
