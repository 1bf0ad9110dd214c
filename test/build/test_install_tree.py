#!/usr/bin/env python3
"""The package installs like a ROS package: `DESTDIR=SCRATCH cmake --install
BUILD` (a staged install of the configured prefix, as a package build does;
catkin's own setup files are installed to absolute paths, so --prefix would
not keep them out of the real prefix) puts the nodes and tools in lib/unik_search, the libraries in lib,
the headers, launch files, configuration and LCM types in share or include,
and what it installs runs from there (every node and tool resolves its shared
libraries from the install prefix; unik_sim answers --help; the launch files
name only installed node types). Usage: test_install_tree.py BUILD_DIR"""
import os
import re
import shutil
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

BUILD = Path(sys.argv.pop(1)).resolve() if len(sys.argv) > 1 else None
ROOT = Path(__file__).resolve().parents[2]


class InstallTree(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        if BUILD is None:
            raise unittest.SkipTest("usage: test_install_tree.py BUILD_DIR")
        cls.destdir = Path(tempfile.mkdtemp(prefix="unik_install_"))
        cache = (BUILD / "CMakeCache.txt").read_text()
        configured = re.search(r"^CMAKE_INSTALL_PREFIX:PATH=(.*)$", cache, re.M).group(1)
        cls.prefix = cls.destdir / configured.lstrip("/")
        proc = subprocess.run(["cmake", "--install", str(BUILD)], stdout=subprocess.PIPE,
                              stderr=subprocess.STDOUT, text=True, env=dict(os.environ, DESTDIR=str(cls.destdir)))
        cls.install_log = proc.stdout
        cls.install_rc = proc.returncode

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.destdir, ignore_errors=True)

    def test_install_succeeds(self):
        self.assertEqual(self.install_rc, 0, self.install_log[-3000:])

    def launch_node_types(self):
        types = set()
        for launch in (ROOT / "launch").rglob("*.launch"):
            for match in re.finditer(r'<node[^>]*pkg="unik_search"[^>]*type="([^"]+)"', launch.read_text()):
                types.add(match.group(1))
        return types

    def test_every_launched_node_is_installed_and_resolves_its_libraries(self):
        bin_dir = self.prefix / "lib" / "unik_search"
        node_types = self.launch_node_types()
        self.assertGreaterEqual(len(node_types), 8, node_types)  # the launch files name the stack's nodes
        env = dict(os.environ, LD_LIBRARY_PATH=f"{self.prefix / 'lib'}:{os.environ.get('LD_LIBRARY_PATH', '')}")
        for node in sorted(node_types | {"unik_sim", "unik_replay", "unik_status", "unik_operator", "unik_keygen"}):
            with self.subTest(node=node):
                exe = bin_dir / node
                self.assertTrue(exe.is_file() and os.access(exe, os.X_OK), f"{exe} not installed")
                ldd = subprocess.run(["ldd", str(exe)], stdout=subprocess.PIPE, text=True, env=env).stdout
                self.assertNotIn("not found", ldd, ldd)
                # The project's own libraries come from the install prefix, not the build tree.
                for line in ldd.splitlines():
                    if "libunik_" in line:
                        self.assertIn(str(self.prefix), line, line)

    def test_share_holds_package_launch_config_and_types(self):
        share = self.prefix / "share" / "unik_search"
        for rel in ["package.xml", "launch/sim_team.launch", "launch/robot.launch", "launch/ground_station.launch",
                    "launch/rviz/ground_station.rviz", "config/robot/default.yaml", "config/sensor/paper.yaml",
                    "lcmtypes/unik_measurement_t.lcm"]:
            with self.subTest(path=rel):
                self.assertTrue((share / rel).is_file(), f"{share / rel} not installed")
        installed = {p.relative_to(ROOT / "config") for p in (ROOT / "config").rglob("*") if p.is_file()}
        missing = [str(p) for p in installed if not (share / "config" / p).is_file()]
        self.assertEqual(missing, [])

    def test_headers_and_libraries(self):
        include = self.prefix / "include" / "unik_search"
        for rel in ["core/estimator.hpp", "core/search_method.hpp", "ros/conversions.hpp", "lcm/durable_log.hpp"]:
            self.assertTrue((include / rel).is_file(), f"{include / rel} not installed")
        for lib in ["unik_core", "unik_ros", "unik_lcm", "unik_lcm_ros", "unik_perception", "unik_perception_ros"]:
            self.assertTrue(list((self.prefix / "lib").glob(f"lib{lib}.*")), f"lib{lib} not installed")

    def test_installed_tools_run(self):
        env = dict(os.environ, LD_LIBRARY_PATH=f"{self.prefix / 'lib'}:{os.environ.get('LD_LIBRARY_PATH', '')}")
        sim = subprocess.run([str(self.prefix / "lib/unik_search/unik_sim"), "--help"], stdout=subprocess.PIPE,
                             stderr=subprocess.STDOUT, text=True, env=env)
        self.assertEqual(sim.returncode, 0, sim.stdout)
        self.assertIn("unik_sim", sim.stdout)
        geojson = subprocess.run([sys.executable, str(self.prefix / "lib/unik_search/belief_geojson.py"), "--help"],
                                 stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        self.assertEqual(geojson.returncode, 0, geojson.stdout)
        # unik_sim's figures are plotted by the installed script beside it.
        self.assertTrue((self.prefix / "lib/unik_search/plot_figures.py").is_file())


if __name__ == "__main__":
    unittest.main()
