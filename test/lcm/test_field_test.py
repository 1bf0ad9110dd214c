#!/usr/bin/env python3
"""scripts/field_test scenarios of the LCM issue, in network namespaces, with
both backends: 3 robots at 30% loss all recover; a 30 s blackout, then
convergence; 4 robots, one killed mid-run, the other three recover; a late
joiner catches up; an adversary flooding garbage and forged packets changes
no belief; every packet delivered twice and reordered gives the same
posterior; lcm-logplayer into a running team member; the harness cleans up
when killed. FieldTestRos (ROS backend: a master, field_robot.launch and
lcm_bridge_node per robot) also kills an estimator mid-run and checks the
respawned one continues with the same belief, and runs the real-robot path
(--executive: executive + sim base, blocked cells, aborted goals) and an
operator's commands (pause/resume, no-go cells, reject) under 30% loss.
About 160 s (agent) and 330 s (ros) on an idle machine; cmake/tests.cmake
runs them in groups of about 80 s (test_field_groups.py checks that the
groups hold every case once).

test_field_test.py [--junit FILE] [unittest args, e.g. FieldTestRos]"""
import json
import os
import re
import signal
import subprocess
import sys
import tempfile
import time
import unittest
from pathlib import Path
from xml.sax.saxutils import escape, quoteattr

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts"))
import unik_netns  # noqa: E402
from unik_harness import keys, lcm_logs  # noqa: E402

FIELD_TEST = ROOT / "scripts" / "field_test"
# Robots integrate the same measurements in different orders; with UnIK's
# lambda_t = 0 the posterior does not depend on the order, so beliefs agree to
# rounding (about 1e-15 seen; one measurement more or less moves them by far
# more, see test_team_link.cpp).
ORDER_TOLERANCE = 1e-12
# A belief against unik_replay of the robot's durable log (the same
# measurements, the same order, the core estimator).
REPLAY_TOLERANCE = 1e-9
# Measurements per robot in the --executive case (travel-dominated: about
# 0.4-0.6 measurements/s per robot, so about 50-75 s), and the share of goals
# aborted on the way: with 30 goals a robot sees no abort with probability
# 0.75^30 = 1.8e-4, so the per-robot abort assertion cannot fail by chance.
EXECUTIVE_BUDGET = 30
EXECUTIVE_ABORT_PROBABILITY = 0.25


def team_log_events(path):
    """Channels of the events on the team's channels in an LCM log."""
    return lcm_logs.channels(path, "UNIK_TEAM_")


def namespaces_of(pid):
    out = subprocess.run(["ip", "netns", "list"], stdout=subprocess.PIPE, text=True).stdout
    return [line.split()[0] for line in out.splitlines() if line.startswith(f"unik-{pid}-")]


class FieldTestBase(unittest.TestCase):
    BACKEND = None

    def setUp(self):
        problem = unik_netns.check_privileges()
        if problem:
            if os.environ.get("CI") == "true":
                self.fail(f"field tests cannot run under CI: {problem}")
            self.skipTest(problem)
        self.tmp = tempfile.TemporaryDirectory(prefix="unik_field_")
        self.out = Path(self.tmp.name)

    def tearDown(self):
        if hasattr(self, "tmp"):
            self.tmp.cleanup()

    def field_test(self, *args, expect_rc=0, timeout=150, out=None):
        """Runs scripts/field_test; expect_rc None: recovery is not asserted."""
        out = Path(out) if out else self.out
        proc = subprocess.Popen([str(FIELD_TEST), "--backend", self.BACKEND, *args, "--out", str(out)],
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        try:
            output, _ = proc.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            proc.send_signal(signal.SIGTERM)
            output, _ = proc.communicate(timeout=30)
            self.fail(f"field_test ran over {timeout} s:\n{output[-3000:]}")
        if expect_rc is None:
            # 3: the team did not converge within --settle (the event it did not reach is in the output).
            self.assertIn(proc.returncode, (0, 1), output[-3000:])
        else:
            self.assertEqual(proc.returncode, expect_rc, output[-3000:])
        self.assertEqual(namespaces_of(proc.pid), [], "namespaces left behind")
        summary = json.loads((out / "summary.json").read_text())
        self.assertGreater((out / "team.lcmlog").stat().st_size, 0)
        return summary, output

    def assert_other_mission_changes_nothing(self, robots, delay_s, *extra, same_beliefs=False, same_recovery=True):
        """Issue 14: mission B runs with mission A's team key while A's team
        log is played into B's network by lcm-logplayer from one more
        namespace: each of A's packets is refused by every robot of B
        (wrong_mission), no foreign measurement gets in, B recovers."""
        a_out, b_out = self.out / "mission_a", self.out / "mission_b"
        a, _ = self.field_test("--robots", str(robots), "--seed", "7", *extra, out=a_out, expect_rc=None)
        played = sum(1 for _ in team_log_events(a_out / "team.lcmlog"))
        self.assertGreater(played, 100)
        # Played once B's bridges listen: delay_s after the start, or (None)
        # once every robot's bridge has logged its start, plus a second for
        # its subscriptions (a fixed delay lost 155 of 338 packets to bridges
        # that came up late on a loaded machine).
        logplayer = f"{ROOT / '.deps' / 'lcm' / 'bin' / 'lcm-logplayer'} -s 4 {a_out / 'team.lcmlog'}"
        if delay_s is None:
            player = self.once_bridges_listen(logplayer, b_out, robots)
        else:
            player = f"sleep {delay_s} && {logplayer}"
        b, _ = self.field_test("--robots", str(robots), "--seed", "7", "--key", str(a_out / "team.key"),
                               "--adversary", player, *extra, out=b_out, expect_rc=None)
        self.assertNotEqual((a_out / "mission").read_text().split()[1], (b_out / "mission").read_text().split()[1])
        self.assertEqual(b["foreign_measurements"], 0)
        if same_recovery:
            self.assertEqual(b["all_recovered"], a["all_recovered"])
        else:
            # Free-running: B's robots still agree with each other exactly.
            self.assert_team_converged(b, range(robots), recovered=False)
        for r in range(robots):
            rejected = b["robots"][str(r)]["rejected"]
            self.assertEqual(rejected.get("wrong_mission", 0), played, f"robot {r}: {rejected}")
            if same_beliefs:  # the agents' actions follow the seed: B believes exactly what A did
                diff = field_test_module().max_difference(
                    field_test_module().read_belief(a_out / f"robot_{r}" / "belief_final.csv"),
                    field_test_module().read_belief(b_out / f"robot_{r}" / "belief_final.csv"))
                self.assertIsNotNone(diff)
                # Up to the integration order (measured: ~1e-15); one
                # measurement more or less moves a belief far more.
                self.assertLess(diff, 1e-4, f"robot {r}")

    @staticmethod
    def once_bridges_listen(command, out, robots):
        """`command`, run once every robot's lcm bridge in `out` has logged its
        start, plus a second for its subscriptions (ROS backend: on a loaded
        machine the bridges come up seconds after the namespaces)."""
        started = f"cat {out}/robot_*/log.txt 2>/dev/null | grep -c 'lcm bridge for robot'"
        return (f"for i in $(seq 1200); do [ \"$({started})\" -ge {robots} ] && break; sleep 0.1; done; "
                f"sleep 1 && {command}")

    def assert_team_converged(self, summary, robots, recovered=True):
        self.assertTrue(summary["same_measurements"], summary)
        self.assertEqual(summary["foreign_measurements"], 0, summary)
        self.assertIsNotNone(summary["max_belief_difference"])
        self.assertLess(summary["max_belief_difference"], ORDER_TOLERANCE)
        for r in robots:
            entry = summary["robots"][str(r)]
            if recovered:
                self.assertTrue(entry["recovered"], f"robot {r}: {entry}")
            self.assertFalse(entry["killed"])


class FieldTest(FieldTestBase):
    """The agent backend (unik_lcm_tool agent: the bridge's TeamLink without ROS)."""
    BACKEND = "agent"

    def test_three_robots_thirty_percent_loss_all_recover(self):
        summary, _ = self.field_test("--robots", "3", "--loss", "0.3", "--seed", "1")
        self.assertTrue(summary["all_recovered"])
        self.assert_team_converged(summary, range(3))
        for r in range(3):
            self.assertEqual(summary["robots"][str(r)]["measurements_from_peers"], 160)

    def test_beliefs_converge_after_a_thirty_second_blackout(self):
        summary, log = self.field_test("--robots", "3", "--blackout", "2:30", "--seed", "1", timeout=200)
        self.assertIn("blackout on", log)
        self.assertIn("blackout off", log)
        self.assert_team_converged(summary, range(3))

    def test_four_robots_one_killed_the_other_three_recover(self):
        summary, log = self.field_test("--robots", "4", "--loss", "0.1", "--kill-robot", "2", "--kill-after", "50",
                                       "--seed", "3")
        self.assertIn("killed robot 2", log)
        self.assertTrue(summary["robots"]["2"]["killed"])
        self.assertLess(summary["robots"]["2"]["measurements_own"], 80, "killed mid-run")
        self.assertTrue(summary["all_recovered"])
        self.assert_team_converged(summary, [0, 1, 3])

    def test_a_late_joiner_catches_up(self):
        summary, _ = self.field_test("--robots", "3", "--late-joiner", "2", "--seed", "4")
        self.assert_team_converged(summary, range(3))
        self.assertEqual(summary["robots"]["2"]["measurements_from_peers"], 160)

    def test_an_adversary_changes_no_belief(self):
        flood = (f"{ROOT / 'scripts' / 'run'} unik_lcm_tool flood --seconds 10 --rate 300 --seed 5 "
                 f"--mission {self.out / 'mission'}")  # the mission id is public
        summary, _ = self.field_test("--robots", "3", "--adversary", flood, "--seed", "5")
        # No foreign measurement reached any log: beliefs are functions of the
        # genuine measurements only.
        self.assert_team_converged(summary, range(3))
        for r in range(3):
            rejected = summary["robots"][str(r)]["rejected"]
            for reason in ("bad_mac", "bad_fingerprint", "bad_length", "too_short"):
                self.assertGreater(rejected.get(reason, 0), 0, f"robot {r}: {rejected}")

    def test_another_missions_traffic_with_the_same_key_changes_nothing(self):
        self.assert_other_mission_changes_nothing(3, 0, same_beliefs=True)

    def test_everything_twice_and_reordered_gives_the_same_posterior(self):
        summary, _ = self.field_test("--robots", "3", "--duplicate", "1", "--reorder", "0.5", "--seed", "6")
        self.assert_team_converged(summary, range(3))
        for r in range(3):
            self.assertGreater(summary["robots"][str(r)]["duplicates_dropped"], 50)

    def test_lcm_logplayer_feeds_a_running_team_member_on_a_separate_url(self):
        """A durable log played with lcm-logplayer on a ttl=0 URL into a
        running team member rebuilds the belief unik_replay computes."""
        run = [str(ROOT / "scripts" / "run")]
        log = self.out / "robot0.lcmlog"
        mission_keys = keys.make_mission_keys(self.out, 2)
        robot_keys = mission_keys.robots
        signed = ["--key", str(mission_keys.team), "--mission", str(mission_keys.mission),
                  "--roster", str(mission_keys.roster)]
        url = "udpm://239.255.76.68:7668?ttl=0"
        listener_dir = self.out / "listener"
        listener_dir.mkdir()
        with unik_netns.Network(log=lambda m: None) as net:
            net.add_host("player")
            writer = net.spawn("player", run + ["unik_lcm_tool", "agent", "--robot", "0", "--team", "1"] + signed +
                                               ["--robot-key", str(robot_keys[0]), "--url", url, "--count", "30", "--rate", "30",
                                                "--seconds", "1.5", "--log", str(log)], self.out / "writer.txt")
            self.assertEqual(writer.wait(timeout=30), 0, (self.out / "writer.txt").read_text())
            listener = net.spawn("player", run + ["unik_lcm_tool", "agent", "--robot", "1", "--team", "2"] + signed +
                                                 ["--robot-key", str(robot_keys[1]), "--url", url, "--count", "0", "--seconds", "5",
                                                  "--out", str(listener_dir)], self.out / "listener.txt")
            time.sleep(1.0)
            player = net.spawn("player", [str(ROOT / ".deps" / "lcm" / "bin" / "lcm-logplayer"), "-s", "4", "-l",
                                          url, str(log)], self.out / "player.txt")
            self.assertEqual(player.wait(timeout=30), 0, (self.out / "player.txt").read_text())
            self.assertEqual(listener.wait(timeout=30), 0, (self.out / "listener.txt").read_text())
        listened = json.loads((listener_dir / "summary.json").read_text())
        self.assertEqual(listened["measurements_from_peers"], 30)
        replay = subprocess.run(run + ["unik_replay", "--log", str(log)] + signed + ["--out", str(self.out / "replay")],
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        self.assertEqual(replay.returncode, 0, replay.stdout)
        expected = (self.out / "replay" / "belief_final.csv").read_text().splitlines()[1:]
        got = (listener_dir / "belief_final.csv").read_text().splitlines()[1:]
        self.assertEqual(len(got), len(expected))
        for a, b in zip(got, expected):
            for x, y in zip(a.split(",")[1:], b.split(",")[1:]):
                self.assertAlmostEqual(float(x), float(y), delta=1e-9)

    def test_cleans_up_when_terminated(self):
        proc = subprocess.Popen([str(FIELD_TEST), "--backend", self.BACKEND, "--robots", "2", "--out", str(self.out)],
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
        for _ in range(100):
            if len(namespaces_of(proc.pid)) >= 3:
                break
            time.sleep(0.1)
        self.assertGreaterEqual(len(namespaces_of(proc.pid)), 3, "namespaces were created")
        time.sleep(1.0)
        proc.send_signal(signal.SIGTERM)
        proc.wait(timeout=30)
        self.assertNotEqual(proc.returncode, 0)
        self.assertEqual(namespaces_of(proc.pid), [])
        leftovers = subprocess.run(["pgrep", "-f", "--", f"--out {self.out}"], stdout=subprocess.PIPE, text=True).stdout
        self.assertEqual(leftovers.strip(), "", "robot processes outlived the harness")


class FieldTestRos(FieldTestBase):
    """The ROS backend: per robot its own master, world stub, estimator,
    planner and lcm_bridge_node (launch/field_robot.launch). 150 measurements
    per robot at 15 Hz unless a test says otherwise."""
    BACKEND = "ros"

    def test_another_missions_traffic_with_the_same_key_changes_nothing(self):
        # The ROS backend runs free on the wall clock, so whether a 2-robot
        # team recovers within its 150 measurements each varies from run to
        # run (one of five runs of mission B did not while A did, under a
        # loaded machine); the agent backend's test compares the beliefs
        # exactly. Here: every packet of A refused, none integrated, B's
        # robots converged.
        self.assert_other_mission_changes_nothing(2, None, same_recovery=False)

    def assert_durable(self, summary, robots):
        """Each robot's belief is what its durable log rebuilds, and every
        robot saw the same ground truth."""
        self.assertTrue(summary["same_ground_truth"], summary)
        self.assertIsNotNone(summary["max_replay_difference"], summary)
        self.assertLess(summary["max_replay_difference"], REPLAY_TOLERANCE)
        for r in robots:
            keys = field_test_module().read_log_keys(self.out / f"robot_{r}" / "measurements.lcmlog")
            self.assertEqual(len(keys), len(set(keys)), f"robot {r} integrated a measurement twice")

    def test_executive_with_blocked_cells_and_aborted_goals(self):
        # The real-robot path per namespace: executive + sim base, free-running,
        # 3 blocked cells and a quarter of goals aborted on the way. Recovery
        # is not asserted: free-running, it depends on timing (seeds 1-3
        # recovered with the occupancy filter at 150 measurements each,
        # docs/ros_executive.md). Asserted: the loop itself. --settle bounds
        # the wait for every robot's full set at about 5x the idle run; a
        # run that misses it fails naming the robots' counts (exit 3), not
        # on a budget a loaded machine misses.
        summary, output = self.field_test("--robots", "3", "--executive", "--blocked", "5,17,40",
                                          "--abort-probability", str(EXECUTIVE_ABORT_PROBABILITY),
                                          "--measurements", str(EXECUTIVE_BUDGET),
                                          "--settle", "300", expect_rc=None, timeout=600)
        self.assert_team_converged(summary, range(3), recovered=False)
        self.assert_durable(summary, range(3))
        aborted = 0
        for r in range(3):
            entry = summary["robots"][str(r)]
            self.assertEqual(entry["mission_state"], "done", entry)
            self.assertEqual(entry["measurements_own"], EXECUTIVE_BUDGET, entry)
            self.assertEqual(entry["executive_measurements"], entry["measurements_own"], entry)
            self.assertEqual(entry["arrivals"], entry["executive_measurements"], "one measurement per arrival")
            self.assertTrue({5, 17, 40} & set(entry["unreachable_cells"]) or entry["goals_aborted"] > 0, entry)
            aborted += entry["goals_aborted"]
        self.assertGreater(aborted, 0, "aborts and blocked cells abort some goals")

    def test_operator_pauses_a_robot_marks_no_go_cells_and_rejects_a_cell_under_loss(self):
        # Issue 12: an operator in one more namespace, 30% loss on every
        # robot. Robot 1 paused then resumed; the 2x2 block 44,45,54,55 made
        # no-go; cell 0 rejected (a corner cell: the assertion is that it ends
        # below the support threshold on every robot and that every robot
        # logged the operator observation, i.e. the command reached each one
        # despite the loss, first-hand or re-sent by a teammate).
        # Issue 19: beside it a rogue holding only the team key (its own
        # operator key in a roster it tagged itself, claiming operator 1)
        # sends abort all, pause 0 and reject 12: none may take effect
        # (before, a command carried only the team key's MAC: all would).
        script = self.out / "operator.txt"
        script.write_text("at 6 no-go add 44,45,54,55\nat 8 pause 1\nat 10 reject 0\nat 20 resume 1\n")
        rogue = self.out / "rogue.txt"
        rogue.write_text("at 7 abort all\nat 9 pause 0\nat 11 reject 12\n")
        summary, output = self.field_test("--robots", "3", "--executive", "--loss", "0.3", "--measurements", "25",
                                          "--operator-script", str(script), "--rogue-operator-script", str(rogue),
                                          "--settle", "120", expect_rc=None, timeout=260)
        self.assertIn("operator pause 1 at", output)
        operator = summary["operator"]
        self.assertTrue(all(c["sent"] for c in operator["commands"]), operator)
        for r in range(3):
            entry = operator["robots"][str(r)]
            self.assertEqual(entry["measurements_in_no_go_cells"], 0, f"robot {r}: {entry}")
            self.assertEqual(entry["operator_observations_logged"], 1, f"robot {r}: {entry}")
            self.assertTrue(entry["honoured"], f"robot {r}: {entry}")
        self.assertLessEqual(operator["robots"]["1"]["measurements_while_paused"], 1, operator)
        self.assertTrue(operator["honoured"], operator)
        self.assertIn("rogue operator abort all at", output)
        rogue_report = summary["rogue_operator"]
        self.assertTrue(all(c["sent"] for c in rogue_report["commands"]), rogue_report)
        for r in range(3):
            self.assertEqual(rogue_report["robots"][str(r)]["rogue_commands_applied"], [], rogue_report)
        self.assertTrue(rogue_report["harmless"], rogue_report)
        self.assert_team_converged(summary, range(3), recovered=False)
        self.assertEqual(summary["robots"]["1"]["measurements_own"], 25)

    def test_three_robots_thirty_percent_loss_converge(self):
        # Recovery is asserted by the agent backend's twin, where the actions
        # follow the seed. Free-running on the wall clock, whether TS-UnIK
        # recovers within 3 x 150 depends on what each robot held when it
        # decided: one CI run ended with all three holding the same 450
        # measurements and the same belief, not recovered. What loss could
        # break is asserted here: every measurement everywhere, the same
        # belief, durable logs.
        summary, _ = self.field_test("--robots", "3", "--loss", "0.3", "--seed", "2", expect_rc=None)
        self.assert_team_converged(summary, range(3), recovered=False)
        self.assert_durable(summary, range(3))
        for r in range(3):
            self.assertEqual(summary["robots"][str(r)]["measurements_own"], 150)
            self.assertEqual(summary["robots"][str(r)]["measurements_from_peers"], 300)

    def test_beliefs_converge_after_a_thirty_second_blackout(self):
        # Every robot takes its 150 measurements alone, inside the blackout;
        # afterwards heartbeats, requests and re-offers bring each the others'.
        # (Recovery is not asserted: robots that cannot share plan worse.)
        summary, log = self.field_test("--robots", "3", "--blackout", "2:30", "--seed", "1", expect_rc=None,
                                       timeout=200)
        self.assertIn("blackout on", log)
        self.assertIn("blackout off", log)
        self.assert_team_converged(summary, range(3), recovered=False)
        self.assert_durable(summary, range(3))
        for r in range(3):
            self.assertEqual(summary["robots"][str(r)]["measurements_from_peers"], 300)

    def test_four_robots_one_killed_the_other_three_converge(self):
        # Recovery is asserted by the agent backend's twin (the actions follow
        # the seed); free-running, it depends on timing like the 30%-loss case.
        summary, log = self.field_test("--robots", "4", "--loss", "0.1", "--kill-robot", "2", "--kill-after", "120",
                                       "--seed", "3", expect_rc=None)
        self.assertIn("killed robot 2", log)
        self.assertTrue(summary["robots"]["2"]["killed"])
        self.assertLess(summary["robots"]["2"]["measurements_own"], 150, "killed mid-run")
        self.assert_team_converged(summary, [0, 1, 3], recovered=False)
        self.assert_durable(summary, [0, 1, 3])
        for r in (0, 1, 3):
            self.assertEqual(summary["robots"][str(r)]["measurements_own"], 150)

    def test_a_late_joiner_catches_up(self):
        summary, _ = self.field_test("--robots", "3", "--late-joiner", "2", "--seed", "4", expect_rc=None,
                                     timeout=200)
        self.assert_team_converged(summary, range(3), recovered=False)
        self.assert_durable(summary, range(3))
        self.assertEqual(summary["robots"]["2"]["measurements_from_peers"], 300)
        # It joined after the others were done: all it has of them came late.
        keys = field_test_module().read_log_keys(self.out / "robot_2" / "measurements.lcmlog")
        self.assertEqual(len(keys), 450)

    def test_an_adversary_changes_no_belief(self):
        flood = (f"{ROOT / 'scripts' / 'run'} unik_lcm_tool flood --seconds 10 --rate 300 --seed 5 "
                 f"--mission {self.out / 'mission'}")  # the mission id is public
        # Flooded once the bridges listen: started with the namespaces, the
        # 10 s flood was over before the bridges were up on a loaded machine.
        summary, _ = self.field_test("--robots", "3", "--adversary", self.once_bridges_listen(flood, self.out, 3),
                                     "--seed", "5", expect_rc=None)
        # Only the robots' own measurements reached any log, and each belief
        # is exactly what its log rebuilds.
        self.assert_team_converged(summary, range(3), recovered=False)
        self.assert_durable(summary, range(3))
        for r in range(3):
            rejected = summary["robots"][str(r)]["rejected"]
            for reason in ("bad_mac", "bad_fingerprint", "bad_length", "too_short"):
                self.assertGreater(rejected.get(reason, 0), 0, f"robot {r}: {rejected}")

    def test_everything_twice_and_reordered_gives_the_same_posterior(self):
        summary, _ = self.field_test("--robots", "3", "--duplicate", "1", "--reorder", "0.5", "--seed", "6",
                                     expect_rc=None)
        self.assert_team_converged(summary, range(3), recovered=False)
        self.assert_durable(summary, range(3))
        for r in range(3):
            self.assertGreater(summary["robots"][str(r)]["duplicates_dropped"], 150)

    def test_a_respawned_estimator_continues_with_the_same_belief(self):
        """Robot 1's estimator is killed (SIGKILL) with 120 measurements in its
        durable log; respawned, it reloads the log, its bridge hands it again
        what it missed meanwhile, and it ends with the belief of the same
        measurements: equal to unik_replay of its log (1e-9) and to its
        teammates' (1e-12), each measurement integrated once."""
        summary, log = self.field_test("--robots", "3", "--loss", "0.1", "--restart-estimator", "1",
                                       "--restart-after", "120", "--seed", "2", expect_rc=None)
        self.assertIn("killed robot 1's estimator (1 process)", log)
        self.assertEqual(summary["estimator_restarts"], {"0": 0, "1": 1, "2": 0})
        # Recovery is not asserted: free-running, it depends on timing (one CI
        # run ended with the same 450 measurements everywhere, not recovered).
        self.assert_team_converged(summary, range(3), recovered=False)
        self.assert_durable(summary, range(3))
        self.assertEqual(summary["robots"]["1"]["measurements_own"], 150)
        self.assertEqual(summary["robots"]["1"]["measurements_from_peers"], 300)
        # The first start found no log; the respawned one reloaded it.
        reloaded = [int(n) for n in re.findall(r"(\d+) measurements reloaded",
                                                read_text(self.out / "robot_1" / "log.txt"))]
        self.assertEqual(len(reloaded), 2, reloaded)
        self.assertEqual(reloaded[0], 0)
        self.assertGreaterEqual(reloaded[1], 120)
        self.assertLess(reloaded[1], 450, "killed before the end")

    def test_lcm_logplayer_feeds_a_running_estimator_on_a_separate_url(self):
        """A robot's durable log played with lcm-logplayer on a ttl=0 URL into a
        running robot.launch (bridge and estimator, its own master) gives the
        belief unik_replay computes from the log."""
        summary, _ = self.field_test("--robots", "2", "--measurements", "30", "--seed", "7", expect_rc=None)
        played = self.out / "robot_0" / "measurements.lcmlog"
        count = len(field_test_module().read_log_keys(played))
        self.assertEqual(count, 60)
        listener = self.out / "listener"
        listener.mkdir()
        # Robot 2 joins the mission: its own key, and a roster that lists it too.
        run = [str(ROOT / "scripts" / "run")]
        keys.keygen("robot", listener / "robot_2.key")
        keys.keygen("roster", listener / "roster", "--key", self.out / "team.key", "--mission", self.out / "mission",
                    "--authority-key", self.out / "authority.key", f"0={self.out / 'robot_0' / 'robot.key.pub'}",
                    f"1={self.out / 'robot_1' / 'robot.key.pub'}", f"2={listener / 'robot_2.key.pub'}")
        url = "udpm://239.255.76.68:7668?ttl=0"
        env = dict(os.environ, ROS_MASTER_URI="http://127.0.0.1:11399", ROS_IP="127.0.0.1",
                   ROS_HOME=str(listener / "ros_home"), ROSCONSOLE_STDOUT_LINE_BUFFERED="1")
        env.pop("ROS_HOSTNAME", None)
        launch = (f"source {ROOT / 'scripts' / 'common.sh'} && unik_env && exec roslaunch -p 11399 --screen "
                  f"unik_search robot.launch id:=2 team_size:=3 grid_width:=10 grid_height:=10 bridge:=true "
                  f"lcm_url:='{url}' team_key:={self.out / 'team.key'} robot_key:={listener / 'robot_2.key'} "
                  f"roster:={listener / 'roster'} durable_log:={listener / 'log.lcmlog'} "
                  f"final_belief:={listener / 'belief_final.csv'} output:=screen")
        with unik_netns.Network(log=lambda m: None) as net:
            net.add_host("player")
            robot = net.spawn("player", ["bash", "-c", launch], listener / "log.txt", env)
            self.assertTrue(wait_until(lambda: "lcm bridge for robot 2" in read_text(listener / "log.txt") and
                                       "estimator for robot 2" in read_text(listener / "log.txt"), 60),
                            read_text(listener / "log.txt")[-3000:])
            player = net.spawn("player", [str(ROOT / ".deps" / "lcm" / "bin" / "lcm-logplayer"), "-s", "4", "-l",
                                          url, str(played)], self.out / "player.txt")
            self.assertEqual(player.wait(timeout=60), 0, read_text(self.out / "player.txt"))
            listened = listener / "log.lcmlog"
            self.assertTrue(wait_until(lambda: len(field_test_module().read_log_keys(listened)) >= count, 30),
                            read_text(listener / "log.txt")[-3000:])
            os.killpg(robot.pid, signal.SIGINT)
            robot.wait(timeout=40)
        self.assertEqual(sorted(field_test_module().read_log_keys(listened)),
                         sorted(field_test_module().read_log_keys(played)))
        replay = subprocess.run([str(ROOT / "scripts" / "run"), "unik_replay", "--log", str(played), "--out",
                                 str(self.out / "replay")], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        self.assertEqual(replay.returncode, 0, replay.stdout)
        mod = field_test_module()
        difference = mod.max_difference(mod.read_belief(listener / "belief_final.csv"),
                                        mod.read_belief(self.out / "replay" / "belief_final.csv"))
        self.assertIsNotNone(difference, read_text(listener / "log.txt")[-3000:])
        self.assertLess(difference, ORDER_TOLERANCE)

    def test_cleans_up_when_terminated(self):
        proc = subprocess.Popen([str(FIELD_TEST), "--robots", "2", "--out", str(self.out)],
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
        self.assertTrue(wait_until(lambda: len(namespaces_of(proc.pid)) >= 3, 10), "namespaces were created")
        self.assertTrue(wait_until(lambda: "lcm bridge for robot" in read_text(self.out / "robot_1" / "log.txt"), 30),
                        "robots were started")
        proc.send_signal(signal.SIGTERM)
        proc.wait(timeout=40)
        self.assertNotEqual(proc.returncode, 0)
        self.assertEqual(namespaces_of(proc.pid), [])
        leftovers = subprocess.run(["pgrep", "-f", "--", str(self.out)], stdout=subprocess.PIPE, text=True).stdout
        self.assertEqual(leftovers.strip(), "", "robot processes outlived the harness")


def wait_until(condition, timeout_s):
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        if condition():
            return True
        time.sleep(0.2)
    return condition()


def read_text(path):
    try:
        return Path(path).read_text(errors="replace")
    except OSError:
        return ""


_FIELD_TEST_MODULE = None


def field_test_module():
    """scripts/field_test as a module (its log and belief readers)."""
    global _FIELD_TEST_MODULE
    if _FIELD_TEST_MODULE is None:
        import importlib.machinery
        import importlib.util
        loader = importlib.machinery.SourceFileLoader("field_test", str(FIELD_TEST))
        spec = importlib.util.spec_from_loader("field_test", loader)
        _FIELD_TEST_MODULE = importlib.util.module_from_spec(spec)
        loader.exec_module(_FIELD_TEST_MODULE)
    return _FIELD_TEST_MODULE


class JUnitResult(unittest.TextTestResult):
    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.cases = []
        self._start = 0.0

    def startTest(self, test):
        self._start = time.monotonic()
        super().startTest(test)

    def _record(self, test, kind, text=""):
        classname = "lcm_field_test." + test.id().split(".")[-2]
        self.cases.append((classname, test.id().split(".")[-1], time.monotonic() - self._start, kind, text))

    def addSuccess(self, test):
        super().addSuccess(test)
        self._record(test, "ok")

    def addFailure(self, test, err):
        super().addFailure(test, err)
        self._record(test, "failure", self._exc_info_to_string(err, test))

    def addError(self, test, err):
        super().addError(test, err)
        self._record(test, "failure", self._exc_info_to_string(err, test))

    def addSkip(self, test, reason):
        super().addSkip(test, reason)
        self._record(test, "skipped", reason)


def main():
    argv = sys.argv[1:]
    junit = None
    if argv[:1] == ["--junit"]:
        junit, argv = argv[1], argv[2:]
    runner = unittest.TextTestRunner(resultclass=JUnitResult, verbosity=2)
    program = unittest.main(argv=[sys.argv[0], *argv], testRunner=runner, exit=False)
    result = program.result
    if junit:
        body = []
        for classname, name, seconds, kind, text in result.cases:
            inner = {"ok": "", "failure": f"<failure message=\"failed\">{escape(text)}</failure>",
                     "skipped": f"<skipped message={quoteattr(text)}/>"}[kind]
            body.append(f'  <testcase classname="{classname}" name="{name}" time="{seconds:.3f}">{inner}</testcase>')
        failures = sum(1 for c in result.cases if c[3] == "failure")
        skipped = sum(1 for c in result.cases if c[3] == "skipped")
        Path(junit).parent.mkdir(parents=True, exist_ok=True)
        Path(junit).write_text('<?xml version="1.0" encoding="UTF-8"?>\n'
                               f'<testsuite name="lcm_field_test" tests="{len(result.cases)}" errors="0" '
                               f'failures="{failures}" skipped="{skipped}">\n' + "\n".join(body) + "\n</testsuite>\n")
    return 0 if result.wasSuccessful() else 1


if __name__ == "__main__":
    sys.exit(main())
