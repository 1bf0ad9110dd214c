#!/usr/bin/env python3
"""scripts/field_test scenarios of the LCM issue, in network namespaces:
3 robots at 30% loss all recover; a 30 s blackout, then convergence; 4
robots, one killed mid-run, the other three recover; a late joiner catches
up; an adversary flooding garbage and forged packets changes no belief;
every packet delivered twice and reordered gives the same posterior; and the
harness cleans up when killed. About 150 s in all.

test_field_test.py [--junit FILE] [unittest args]"""
import json
import os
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

FIELD_TEST = ROOT / "scripts" / "field_test"
# Robots integrate the same measurements in different orders: beliefs agree
# to floating-point reordering error (test_team_link.cpp shows one
# measurement more or less moves them by far more).
ORDER_TOLERANCE = 1e-4


def namespaces_of(pid):
    out = subprocess.run(["ip", "netns", "list"], stdout=subprocess.PIPE, text=True).stdout
    return [line.split()[0] for line in out.splitlines() if line.startswith(f"unik-{pid}-")]


class FieldTest(unittest.TestCase):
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

    def field_test(self, *args, expect_rc=0, timeout=150):
        proc = subprocess.Popen([str(FIELD_TEST), *args, "--out", str(self.out)], stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT, text=True)
        try:
            output, _ = proc.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            proc.send_signal(signal.SIGTERM)
            output, _ = proc.communicate(timeout=30)
            self.fail(f"field_test ran over {timeout} s:\n{output[-3000:]}")
        self.assertEqual(proc.returncode, expect_rc, output[-3000:])
        self.assertEqual(namespaces_of(proc.pid), [], "namespaces left behind")
        summary = json.loads((self.out / "summary.json").read_text())
        self.assertGreater((self.out / "team.lcmlog").stat().st_size, 0)
        return summary, output

    def assert_team_converged(self, summary, robots):
        self.assertTrue(summary["same_measurements"], summary)
        self.assertIsNotNone(summary["max_belief_difference"])
        self.assertLess(summary["max_belief_difference"], ORDER_TOLERANCE)
        for r in robots:
            entry = summary["robots"][str(r)]
            self.assertTrue(entry["recovered"], f"robot {r}: {entry}")
            self.assertFalse(entry["killed"])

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
        flood = f"{ROOT / 'scripts' / 'run'} unik_lcm_tool flood --seconds 10 --rate 300 --seed 5"
        summary, _ = self.field_test("--robots", "3", "--adversary", flood, "--seed", "5")
        # No foreign measurement reached any log: beliefs are functions of the
        # genuine measurements only.
        self.assert_team_converged(summary, range(3))
        for r in range(3):
            rejected = summary["robots"][str(r)]["rejected"]
            for reason in ("bad_mac", "bad_fingerprint", "bad_length", "too_short"):
                self.assertGreater(rejected.get(reason, 0), 0, f"robot {r}: {rejected}")

    def test_everything_twice_and_reordered_gives_the_same_posterior(self):
        summary, _ = self.field_test("--robots", "3", "--duplicate", "1", "--reorder", "0.5", "--seed", "6")
        self.assert_team_converged(summary, range(3))
        for r in range(3):
            self.assertGreater(summary["robots"][str(r)]["duplicates_dropped"], 50)

    def test_lcm_logplayer_feeds_a_running_team_member_on_a_separate_url(self):
        """A durable log played with lcm-logplayer on a ttl=0 URL into a
        running team member rebuilds the belief unik_replay computes."""
        run = [str(ROOT / "scripts" / "run")]
        key, log = self.out / "team.key", self.out / "robot0.lcmlog"
        subprocess.run(run + ["unik_lcm_tool", "keygen", str(key)], check=True, stdout=subprocess.DEVNULL)
        url = "udpm://239.255.76.68:7668?ttl=0"
        listener_dir = self.out / "listener"
        listener_dir.mkdir()
        with unik_netns.Network(log=lambda m: None) as net:
            net.add_host("player")
            writer = net.spawn("player", run + ["unik_lcm_tool", "agent", "--robot", "0", "--team", "1", "--key",
                                                str(key), "--url", url, "--count", "30", "--rate", "30",
                                                "--seconds", "1.5", "--log", str(log)], self.out / "writer.txt")
            self.assertEqual(writer.wait(timeout=30), 0, (self.out / "writer.txt").read_text())
            listener = net.spawn("player", run + ["unik_lcm_tool", "agent", "--robot", "1", "--team", "2", "--key",
                                                  str(key), "--url", url, "--count", "0", "--seconds", "5",
                                                  "--out", str(listener_dir)], self.out / "listener.txt")
            time.sleep(1.0)
            player = net.spawn("player", [str(ROOT / ".deps" / "lcm" / "bin" / "lcm-logplayer"), "-s", "4", "-l",
                                          url, str(log)], self.out / "player.txt")
            self.assertEqual(player.wait(timeout=30), 0, (self.out / "player.txt").read_text())
            self.assertEqual(listener.wait(timeout=30), 0, (self.out / "listener.txt").read_text())
        listened = json.loads((listener_dir / "summary.json").read_text())
        self.assertEqual(listened["measurements_from_peers"], 30)
        replay = subprocess.run(run + ["unik_replay", "--log", str(log), "--out", str(self.out / "replay")],
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        self.assertEqual(replay.returncode, 0, replay.stdout)
        expected = (self.out / "replay" / "belief_final.csv").read_text().splitlines()[1:]
        got = (listener_dir / "belief_final.csv").read_text().splitlines()[1:]
        self.assertEqual(len(got), len(expected))
        for a, b in zip(got, expected):
            for x, y in zip(a.split(",")[1:], b.split(",")[1:]):
                self.assertAlmostEqual(float(x), float(y), delta=1e-9)

    def test_cleans_up_when_terminated(self):
        proc = subprocess.Popen([str(FIELD_TEST), "--robots", "2", "--out", str(self.out)],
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


class JUnitResult(unittest.TextTestResult):
    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.cases = []
        self._start = 0.0

    def startTest(self, test):
        self._start = time.monotonic()
        super().startTest(test)

    def _record(self, test, kind, text=""):
        self.cases.append((test.id().split(".")[-1], time.monotonic() - self._start, kind, text))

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
        for name, seconds, kind, text in result.cases:
            inner = {"ok": "", "failure": f"<failure message=\"failed\">{escape(text)}</failure>",
                     "skipped": f"<skipped message={quoteattr(text)}/>"}[kind]
            body.append(f'  <testcase classname="lcm_field_test" name="{name}" time="{seconds:.3f}">{inner}</testcase>')
        failures = sum(1 for c in result.cases if c[2] == "failure")
        skipped = sum(1 for c in result.cases if c[2] == "skipped")
        Path(junit).parent.mkdir(parents=True, exist_ok=True)
        Path(junit).write_text('<?xml version="1.0" encoding="UTF-8"?>\n'
                               f'<testsuite name="lcm_field_test" tests="{len(result.cases)}" errors="0" '
                               f'failures="{failures}" skipped="{skipped}">\n' + "\n".join(body) + "\n</testsuite>\n")
    return 0 if result.wasSuccessful() else 1


if __name__ == "__main__":
    sys.exit(main())
