#!/usr/bin/env python3
"""unik_harness without root, network or a build: the flag parsers at their
limits and on bad input (each message names what is wrong), the supervisor
on small shell commands (process groups with their children stopped,
SIGINT -> SIGTERM -> SIGKILL for a process that ignores the first two,
newest first, waits that end on the event, on a watched process's exit or
with the awaited event named at the deadline, signals), scenario events on
synthetic state, and the key setup's unik_keygen calls (a stand-in keygen)."""
import argparse
import io
import os
import signal
import stat
import sys
import tempfile
import time
import unittest
from contextlib import redirect_stderr
from pathlib import Path
from types import SimpleNamespace

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from unik_harness import flags, ground_station, keys, supervise  # noqa: E402
from unik_harness.events import Event, EventMissed, Scenario  # noqa: E402

# Waits in these tests are on events; the deadlines (10 s) only bound a hang.
HANG_S = 10.0


class Flags(unittest.TestCase):
    def bad(self, parse, text, message):
        with self.assertRaises(argparse.ArgumentTypeError) as caught:
            parse(text)
        self.assertIn(message, str(caught.exception))

    def test_integer_limits_and_bad_text(self):
        parse = flags.integer(1, 64)
        self.assertEqual([parse("1"), parse("64"), parse("007")], [1, 64, 7])
        self.bad(parse, "0", "0 is outside [1, 64]")
        self.bad(parse, "65", "65 is outside [1, 64]")
        for text in ("two", "-1", "1.5", "", " 3", "1e3"):
            self.bad(parse, text, f"'{text}' is not an integer in [1, 64]")
        self.assertEqual(flags.integer(-5, 5)("-5"), -5)

    def test_number_and_probability(self):
        self.assertEqual([flags.probability("0"), flags.probability("1"), flags.probability(".25")], [0.0, 1.0, 0.25])
        for text in ("1.5", "-0.1", "nan", "inf", "x"):
            self.bad(flags.probability, text, f"'{text}' is not a number in [0, 1]")
        terrain = flags.number(0.0, 0.9, hi_open=True, unit=" of metres")
        self.assertEqual(terrain("0.89"), 0.89)
        self.bad(terrain, "0.9", "'0.9' is not a number of metres in [0, 0.9)")

    def test_grid_with_the_tools_limits(self):
        demo, field = flags.grid(64), flags.grid(99)
        self.assertEqual(demo("16x8"), flags.Grid(16, 8))
        self.assertEqual(demo("64x64"), (64, 64))
        self.assertEqual(field("99x1"), (99, 1))
        self.bad(demo, "16", "'16' is not WxH (e.g. 16x16)")
        self.bad(demo, "0x4", "each side must be in [1, 64], got 0x4")
        self.bad(demo, "65x1", "each side must be in [1, 64], got 65x1")
        self.bad(field, "100x4", "each side must be in [1, 99], got 100x4")
        self.bad(flags.grid(2000, max_cells=1 << 20), "1025x1024", "1025x1024 is 1049600 cells, more than 1048576")
        self.assertEqual(flags.grid_text(flags.Grid(3, 4)), "3x4")

    def test_sensor_by_name_or_file(self):
        parse = flags.sensor(("paper", "precise"), extra=("camera",))
        paper = parse("paper")
        self.assertEqual(paper.name, "paper")
        self.assertTrue(Path(paper.path).is_file(), paper.path)
        self.assertEqual(Path(paper.path).name, "paper.yaml")
        self.assertEqual(parse("camera"), flags.Sensor("camera", None))
        with tempfile.TemporaryDirectory() as d:
            own = Path(d) / "mine.yaml"
            own.write_text("sensor: {}\n")
            # A file named like a sensor is a file, never that sensor.
            camera = Path(d) / "camera.yaml"
            camera.write_text("sensor: {}\n")
            self.assertEqual(parse(str(own)), flags.Sensor(str(own.resolve()), str(own.resolve())))
            self.assertEqual(parse(str(camera)), flags.Sensor(str(camera.resolve()), str(camera.resolve())))
            self.bad(parse, str(Path(d) / "absent.yaml"), "is not a sensor name (paper, precise, camera) nor a YAML file")
        self.bad(parse, "lidar", "'lidar' is not a sensor name (paper, precise, camera) nor a YAML file")
        self.bad(flags.sensor(("paper",)), "camera", "'camera' is not a sensor name (paper) nor a YAML file")

    def test_cells(self):
        self.assertEqual(flags.cells(""), [])
        self.assertEqual(flags.cells("5,17,40"), [5, 17, 40])
        for text in ("4,x", "1,,2", "-1", "3,"):
            self.bad(flags.cells, text, f"'{text}' is not comma-separated cell indices")
        flags.check_cells("--blocked", [0, 15], flags.Grid(4, 4))
        with self.assertRaisesRegex(flags.UsageError, r"^--blocked: cell 16 is off the 4x4 grid \(0\.\.15\)$"):
            flags.check_cells("--blocked", [3, 16, 20], flags.Grid(4, 4))

    def test_origin(self):
        self.assertEqual(flags.origin("47.3769,8.5417,10"), (47.3769, 8.5417, 10.0))
        self.assertEqual(flags.origin("-33.5,-70.25"), (-33.5, -70.25, 0.0))
        for text in ("north", "1", "1,2,3,4", "nan,0", "1,,2"):
            with self.assertRaisesRegex(ValueError, f"--origin '{text}' is not LAT,LON\\[,YAW_DEG\\]"):
                flags.origin(text)
        for text in ("90,0", "-90,0", "0,180.5", "100,0"):
            with self.assertRaisesRegex(ValueError, "is not a latitude in \\(-90, 90\\) and longitude in \\[-180, 180\\]"):
                flags.origin(text)
        self.assertEqual(flags.geo_origin("1,2"), (1.0, 2.0, 0.0))
        with self.assertRaisesRegex(flags.UsageError, r"^--origin 100,0: origin 100\.0,0\.0 is not a latitude"):
            flags.geo_origin("100,0")
        with self.assertRaisesRegex(flags.UsageError, r"^--origin 'north' is not LAT,LON\[,YAW_DEG\]$"):
            flags.geo_origin("north")

    def test_utm_goes_through_unik_geo_and_reports_its_message(self):
        # A stand-in unik_geo: the real projection is tested in test_geo.cpp and test_belief_geojson.py.
        with tempfile.TemporaryDirectory() as d:
            geo = Path(d) / "unik_geo"
            geo.write_text('#!/bin/sh\n[ "$1" = --utm ] || exit 9\n'
                           'case "$2" in 38N,*) echo 33.3,44.4,0.33 ;; 61N,*) echo "zone 61 is not in 1..60" >&2; '
                           'exit 2 ;; *) echo 95,0,0 ;; esac\n')
            geo.chmod(geo.stat().st_mode | stat.S_IXUSR)
            old = os.environ.get("UNIK_GEO")
            os.environ["UNIK_GEO"] = str(geo)
            try:
                self.assertEqual(flags.geo_origin("0,0", "38N,444140.54,3684706.36"), (33.3, 44.4, 0.33))
                with self.assertRaisesRegex(flags.UsageError, r"^--utm 61N,500000,0: zone 61 is not in 1\.\.60$"):
                    flags.geo_origin(None, "61N,500000,0")
                with self.assertRaisesRegex(flags.UsageError, r"^--utm 1N,0,0: origin 95.0,0.0 is not a latitude"):
                    flags.geo_origin(None, "1N,0,0")
                os.environ["UNIK_GEO"] = str(Path(d) / "absent")
                with self.assertRaisesRegex(flags.UsageError, "--utm needs unik_geo, not found at"):
                    flags.geo_origin(None, "38N,1,1")
            finally:
                if old is None:
                    del os.environ["UNIK_GEO"]
                else:
                    os.environ["UNIK_GEO"] = old

    def test_help_gives_the_defaults_that_are_set(self):
        p = argparse.ArgumentParser(prog="tool", formatter_class=flags.HelpFormatter)
        p.add_argument("--loss", type=float, default=0.0, help="per packet")
        p.add_argument("--grid", default="10x10", help="WxH cells, each side 1..99")
        p.add_argument("--key", help="a file (default: a fresh one)")
        p.add_argument("--out", help="output folder")
        p.add_argument("--bag", action="store_true", help="record")
        text = " ".join(p.format_help().split())
        self.assertIn("per packet (default: 0.0)", text)
        self.assertIn("each side 1..99 (default: 10x10)", text)
        self.assertIn("a file (default: a fresh one) ", text)
        self.assertNotIn("None", text)
        self.assertNotIn("False", text)


def group_alive(pgid):
    """True while a process of group pgid runs (zombies left out: this machine's
    init may not reap orphans)."""
    for stat_file in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat_file.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if fields[0] != "Z" and int(fields[2]) == pgid:
            return True
    return False


def pid_alive(pid):
    """True while pid runs (a zombie counts as gone)."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().split(")")[-1].split()[0] != "Z"
    except OSError:
        return False


class Supervise(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = Path(self.tmp.name)

    def tearDown(self):
        self.tmp.cleanup()

    def wait_for_file(self, path):
        end = time.monotonic() + HANG_S
        while not (path.exists() and path.read_text().strip()) and time.monotonic() < end:
            time.sleep(0.02)
        self.assertTrue(path.exists(), path)

    def test_output_goes_to_the_log_and_the_whole_group_is_stopped(self):
        log, child = self.dir / "log.txt", self.dir / "child.pid"
        # A shell's background child ignores SIGINT: SIGTERM stops it, after grace_s.
        with supervise.Supervisor(grace_s=1.0) as sup:
            # The leader and a child of its own (sleep in the background): both in the group.
            p = sup.start("sleeper", ["sh", "-c", f"echo hello; sleep 300 & echo $! > {child}; wait"], log)
            self.wait_for_file(child)
            grandchild = int(child.read_text())
            self.assertTrue(p.running() and pid_alive(grandchild))
            self.assertEqual(os.getpgid(grandchild), p.pid)
            self.assertTrue(sup.stop(p))
            self.assertFalse(group_alive(p.pid))
            self.assertFalse(pid_alive(grandchild))
        self.assertEqual(log.read_text(), "hello\n")

    def test_a_process_that_ignores_sigint_and_sigterm_is_killed(self):
        marks = self.dir / "marks.txt"
        script = (f"trap 'echo INT >> {marks}' INT; trap 'echo TERM >> {marks}' TERM; echo up >> {marks}; "
                  "while :; do sleep 0.05; done")
        sup = supervise.Supervisor(grace_s=0.5)
        p = sup.start("stubborn", ["sh", "-c", script], self.dir / "log.txt")
        self.wait_for_file(marks)
        self.assertTrue(sup.stop(p))
        self.assertEqual(p.returncode, -signal.SIGKILL)
        self.assertEqual(marks.read_text().split(), ["up", "INT", "TERM"])

    def test_stop_all_stops_the_newest_first_and_each_before_the_next(self):
        order = self.dir / "order.txt"
        with supervise.Supervisor(grace_s=1.0) as sup:
            for name in ("master", "team", "monitor"):
                ready = self.dir / f"{name}.ready"
                sup.start(name, ["sh", "-c", f"trap 'sleep 0.2; echo {name} >> {order}; exit 0' INT; "
                                             f"touch {ready}; sleep 300 & wait"], self.dir / f"{name}.txt")
                sup.wait_until(ready.exists, f"{name} ready", timeout_s=HANG_S, poll_s=0.02)
        self.assertEqual(order.read_text().split(), ["monitor", "team", "master"])
        self.assertFalse(any(p.group_alive() for p in sup.processes))

    def test_wait_until_ends_on_the_event_a_watched_exit_or_the_deadline(self):
        flag = self.dir / "flag"
        with supervise.Supervisor() as sup:
            sup.start("writer", ["sh", "-c", f"sleep 0.3; touch {flag}"], self.dir / "w.txt")
            self.assertTrue(sup.wait_until(flag.exists, "the flag", timeout_s=HANG_S, poll_s=0.02))
            short = sup.start("short", ["sh", "-c", "exit 3"], self.dir / "short.txt")
            with self.assertRaises(supervise.ProcessExited) as caught:
                sup.wait_until(lambda: False, "never", watch=[short], poll_s=0.02)
            self.assertIn("short exited (status 3", str(caught.exception))
            start = time.monotonic()
            with self.assertRaises(supervise.DeadlineMissed) as caught:
                sup.wait_until(lambda: False, "the team's first measurement", timeout_s=0.3, poll_s=0.02,
                               detail=lambda: "0 of 4 robots")
            self.assertGreaterEqual(time.monotonic() - start, 0.3)
            self.assertRegex(str(caught.exception),
                             r"^after 0\.\d s: not reached: the team's first measurement \(0 of 4 robots\)$")
            self.assertEqual(caught.exception.what, "the team's first measurement")

    def test_a_signal_raises_interrupted_and_everything_is_stopped(self):
        with self.assertRaises(supervise.Interrupted) as caught:
            with supervise.Supervisor() as sup:
                p = sup.start("sleeper", ["sleep", "300"], self.dir / "log.txt")
                os.kill(os.getpid(), signal.SIGTERM)
                time.sleep(HANG_S)  # the handler raises here
        self.assertEqual(caught.exception.code, 128 + signal.SIGTERM)
        self.assertFalse(group_alive(p.pid))
        self.assertIs(signal.getsignal(signal.SIGTERM), signal.SIG_DFL)

    def test_a_signal_only_counts_when_the_tool_stops_in_its_own_order(self):
        with supervise.Supervisor(raise_on_signal=False) as sup:
            p = sup.start("sleeper", ["sleep", "300"], self.dir / "log.txt")
            os.kill(os.getpid(), signal.SIGINT)
            self.assertFalse(sup.wait_until(lambda: False, "never", timeout_s=HANG_S, poll_s=0.02))
            self.assertEqual(sup.interrupted, signal.SIGINT)
            self.assertTrue(p.running())
        self.assertFalse(group_alive(p.pid))

    def test_pause_waits_its_time_and_ends_early_on_a_signal(self):
        with supervise.Supervisor(raise_on_signal=False) as sup:
            start = time.monotonic()
            self.assertTrue(sup.pause(0.3, poll_s=0.05))
            self.assertGreaterEqual(time.monotonic() - start, 0.3)
            os.kill(os.getpid(), signal.SIGINT)
            start = time.monotonic()
            self.assertFalse(sup.pause(HANG_S, poll_s=0.02))
            self.assertLess(time.monotonic() - start, HANG_S)


class GroundStationView(unittest.TestCase):
    # The board as unik_status draws it: a row per robot, its state last.
    BOARD = ("team belief: p 0.91 max, 3 cells >= 0.5\n"
             "robot  heard  state      own  pose        status\n"
             "0      0.4 s  measuring  12   (3, 4)      ok\n"
             "1      0.9 s  driving    11   (10, 2)     ok\n"
             "2      7.8 s  sensing    6    (8, 8)      STALE\n")

    def test_the_event_is_every_robot_ok_or_one_stale_and_the_others_ok(self):
        shows = ground_station.board_shows
        self.assertTrue(shows(self.BOARD, 3, when_stale=2))
        self.assertFalse(shows(self.BOARD, 3, when_stale=1))  # robot 1 is ok, not STALE
        self.assertFalse(shows(self.BOARD, 3, when_stale=None))  # robot 2 is not ok
        self.assertTrue(shows(self.BOARD.replace("STALE", "ok"), 3, when_stale=None))
        self.assertFalse(shows(self.BOARD.replace("STALE", "ok"), 4, when_stale=None))  # robot 3 not on the board
        self.assertFalse(shows("", 1, when_stale=None))

    def bad(self, argv, message):
        with self.assertRaises(SystemExit) as caught, redirect_stderr(io.StringIO()) as err:
            ground_station.parse_args(argv)
        self.assertEqual(caught.exception.code, 2)
        self.assertIn(message, err.getvalue())

    def test_bad_arguments_name_the_flag_and_exit_2(self):
        key = Path(tempfile.mkdtemp()) / "team.key"
        key.write_text("k")
        good = ["--out", "o", "--key", str(key), "--mission", str(key), "--team-size", "3", "--grid", "16x16"]
        args = ground_station.parse_args(good + ["--screenshot", "s.png", "--when-stale", "2"])
        self.assertEqual((args.team_size, args.grid, args.when_stale, args.wait, args.stale_after),
                         (3, flags.Grid(16, 16), 2, 120, 3.0))
        self.bad(good[:2] + ["--key", "/no/such/key"] + good[4:], "argument --key: '/no/such/key' is not a file")
        self.bad(good[:-2] + ["--grid", "16"], "argument --grid: '16' is not WxH")
        self.bad(good + ["--team-size", "0"], "argument --team-size: 0 is outside [1, 1024]")
        self.bad(good + ["--when-stale", "1"], "--when-stale needs --screenshot")
        self.bad(good + ["--screenshot", "s.png", "--when-stale", "3"],
                 "--when-stale: 3 is not a robot of the team (0..2)")
        self.bad(good + ["--stale-after", "-1"], "argument --stale-after: '-1' is not a number of seconds")


def state(now, **values):
    return SimpleNamespace(now=now, **values)


class Events(unittest.TestCase):
    def test_events_are_reached_in_order_once_with_their_actions(self):
        taken = []
        scenario = Scenario([
            Event("robot 0 started", lambda s: True, action=lambda s: taken.append(("start", s.now))),
            Event("blackout on at 5 s", lambda s: s.now >= 5, action=lambda s: taken.append(("on", s.now))),
            Event("blackout off at 8 s", lambda s: s.now >= 8, after=["blackout on at 5 s"],
                  action=lambda s: taken.append(("off", s.now))),
        ])
        for now in (0.0, 4.9, 5.0, 6.0, 8.5, 9.0):
            scenario.step(state(now))
        self.assertEqual(taken, [("start", 0.0), ("on", 5.0), ("off", 8.5)])
        self.assertEqual(scenario.reached, {"robot 0 started": 0.0, "blackout on at 5 s": 5.0,
                                            "blackout off at 8 s": 8.5})
        self.assertEqual(scenario.pending(), [])
        self.assertIsNone(scenario.finished)

    def test_a_condition_is_not_asked_before_the_events_it_waits_on(self):
        asked = []
        scenario = Scenario([Event("clock", lambda s: s.now >= 2),
                             Event("command", lambda s: asked.append(s.now) or True, after=["clock"])])
        scenario.step(state(1.0))
        self.assertEqual(asked, [])
        scenario.step(state(2.0))  # both in the same step: clock first
        self.assertEqual(asked, [2.0])
        self.assertEqual(scenario.reached, {"clock": 2.0, "command": 2.0})

    def test_hold_needs_the_condition_without_a_break_and_final_ends(self):
        same = {0.0: False, 1.0: True, 2.0: False, 3.0: True, 4.0: True, 4.9: True, 5.0: True, 6.0: True}
        scenario = Scenario([Event("the same set for 2 s", lambda s: same[s.now], hold_s=2.0, final=True),
                             Event("after the end", lambda s: s.now >= 5.5)])
        for now in sorted(same):
            scenario.step(state(now))
            if scenario.finished:
                break
        self.assertEqual(scenario.reached, {"the same set for 2 s": 5.0})
        self.assertEqual(scenario.finished.name, "the same set for 2 s")

    def test_a_deadline_missed_names_the_event_or_the_one_it_waits_on(self):
        def converged(s):
            return s.held == 150

        end = Event("every robot holding its 150 own", converged, deadline_s=60.0, after=["adversary exited"],
                    final=True, detail=lambda s: f"held: robot 0 {s.held}/150")
        scenario = Scenario([Event("adversary exited", lambda s: s.exited), end])
        scenario.step(state(59.0, held=150, exited=False))
        with self.assertRaises(EventMissed) as caught:
            scenario.step(state(60.5, held=150, exited=False))
        self.assertEqual(caught.exception.unreached.name, "adversary exited")
        self.assertEqual(str(caught.exception), "at 60.5 s, past the deadline of 60 s: not reached: adversary exited "
                                                "(before: every robot holding its 150 own); held: robot 0 150/150")
        scenario = Scenario([Event("adversary exited", lambda s: s.exited), end])
        scenario.step(state(1.0, held=3, exited=True))
        with self.assertRaises(EventMissed) as caught:
            scenario.step(state(61.0, held=149, exited=True))
        self.assertIs(caught.exception.unreached, end)
        self.assertIn("not reached: every robot holding its 150 own; held: robot 0 149/150", str(caught.exception))

    def test_names_are_distinct_and_waits_known(self):
        with self.assertRaisesRegex(ValueError, "distinct names"):
            Scenario([Event("a", bool), Event("a", bool)])
        with self.assertRaisesRegex(ValueError, "'b' waits on unknown events \\['c'\\]"):
            Scenario([Event("a", bool), Event("b", bool, after=["c"])])


class Keys(unittest.TestCase):
    def test_the_keygen_calls_and_stale_files_removed_first(self):
        calls = []

        def keygen(*args):
            written = Path(args[1])
            self.assertFalse(written.exists(), f"{written} was not removed before unik_keygen {args[0]}")
            calls.append([str(a) for a in args])
            written.write_text(args[0])

        with tempfile.TemporaryDirectory() as d:
            out = Path(d)
            for stale in ("team.key", "mission", "observer.key", "observer.key.pub", "operator.key", "roster"):
                (out / stale).write_text("stale")
            made = keys.make_mission_keys(out, 2, mission_id="ab" * 16, keygen=keygen)
            self.assertEqual(calls, [
                ["team", f"{d}/team.key"], ["authority", f"{d}/authority.key"],
                ["mission", f"{d}/mission", "--authority", f"{d}/authority.key.pub", "--id", "ab" * 16],
                ["robot", f"{d}/robot_0/robot.key"], ["robot", f"{d}/robot_1/robot.key"],
                ["observer", f"{d}/observer.key"], ["operator", f"{d}/operator.key"],
                ["roster", f"{d}/roster", "--key", f"{d}/team.key", "--mission", f"{d}/mission",
                 "--authority-key", f"{d}/authority.key",
                 f"0={d}/robot_0/robot.key.pub", f"1={d}/robot_1/robot.key.pub", "--observer",
                 f"{d}/observer.key.pub", "--operator", f"{d}/operator.key.pub"]])
            self.assertFalse((out / "observer.key.pub").exists())
            self.assertEqual(made.team, out / "team.key")
            self.assertEqual(made.robots, [out / "robot_0" / "robot.key", out / "robot_1" / "robot.key"])
            self.assertEqual(made.operator, out / "operator.key")
            self.assertFalse((out / "operator.key").read_text() == "stale")
            # A given team key is used as it is, never made or removed.
            calls.clear()
            given = out / "field.key"
            given.write_text("the team's")
            made = keys.make_mission_keys(out, 1, team_key=given, keygen=keygen)
            self.assertEqual([c[0] for c in calls], ["authority", "mission", "robot", "observer", "operator", "roster"])
            self.assertEqual(calls[1], ["mission", f"{d}/mission", "--authority", f"{d}/authority.key.pub"])
            self.assertEqual(made.team, given)
            self.assertEqual(given.read_text(), "the team's")


if __name__ == "__main__":
    unittest.main()
