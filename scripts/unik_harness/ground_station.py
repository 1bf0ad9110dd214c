#!/usr/bin/env python3
"""scripts/ground_station_view: the ground station as a person runs it against
a team: its own ROS master, ground_station.launch (observer bridge, team
estimator, team_view_node, RViz) and unik_status in a tmux pane.
scripts/field_test --ground-station runs it in the field test's extra network
namespace; on a laptop in the field run ground_station.launch itself
(docs/ground_station.md)."""
import argparse
import os
import re
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from unik_harness import flags  # noqa: E402
from unik_harness.env import unik_env  # noqa: E402
from unik_harness.supervise import DeadlineMissed, ProcessExited, Supervisor  # noqa: E402
from unik_harness.view import Display  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
MASTER_PORT = 11390  # the station's own master, on its namespace's loopback under field_test
REDRAW_S = 3.0  # [s] RViz redraws at 1 Hz (team_view_node republishes every second)
BOARD_SIZE = ("110", "24")  # the tmux pane unik_status draws in, columns x rows

EPILOG = """\
Exit status: 0; 1 when the station could not start or the event was not seen;
2 on bad arguments."""


def log(message):
    print(f"ground_station_view: {message}", file=sys.stderr, flush=True)


def parse_args(argv):
    p = argparse.ArgumentParser(prog="scripts/ground_station_view", description=__doc__.split("\n\n")[0],
                                epilog=EPILOG, formatter_class=flags.HelpFormatter)
    p.add_argument("--out", required=True, metavar="DIR",
                   help="logs (DIR/launch.txt), the board (DIR/board.txt), bridge counts (DIR/bridge.json)")
    p.add_argument("--key", required=True, type=flags.existing_file, metavar="TEAM_KEY",
                   help="the team key file of the robots")
    p.add_argument("--mission", required=True, type=flags.existing_file, metavar="FILE",
                   help="the mission file of the robots")
    p.add_argument("--team-size", required=True, type=flags.integer(1, 1024), metavar="N",
                   help="robots in the team, 1..1024")
    p.add_argument("--grid", required=True, type=flags.grid(1024), metavar="WxH",
                   help="the robots' grid, each side 1..1024")
    p.add_argument("--observer-key", type=flags.existing_file, metavar="FILE",
                   help="the station's observer key, in the mission's roster (none: it checks signatures)")
    p.add_argument("--headless", action="store_true",
                   help="RViz on a virtual screen (Xvfb, 1400x900) even with $DISPLAY set; without $DISPLAY always so")
    p.add_argument("--screenshot", metavar="FILE",
                   help="once the board shows the event below, wait 3 s (RViz redraws at 1 Hz), write FILE (PNG "
                        "of the screen) and DIR/board.txt, and stop; without it the view runs until RViz is closed "
                        "or the run stops")
    p.add_argument("--when-stale", type=flags.integer(0, 1023), metavar="ROBOT",
                   help="--screenshot: the event is robot ROBOT shown STALE and every other robot ok "
                        "(default: every robot ok)")
    p.add_argument("--wait", type=flags.integer(0, 86400), default=120, metavar="S",
                   help="--screenshot: at most S seconds for the event, then shoot anyway and say so")
    p.add_argument("--stale-after", type=flags.number(0.0, 86400.0, unit=" of seconds"), default=3.0, metavar="S",
                   help="[s] robots not heard this long are greyed (bridge/peer_stale_after)")
    args = p.parse_args(argv)
    if args.when_stale is not None:
        if args.screenshot is None:
            p.error("--when-stale needs --screenshot")
        if args.when_stale >= args.team_size:
            p.error(f"--when-stale: {args.when_stale} is not a robot of the team (0..{args.team_size - 1})")
    return args


def board_shows(board, team_size, when_stale):
    """True when the board (unik_status's text) lists every robot ok, or robot
    when_stale STALE and every other ok."""
    ok_wanted = team_size
    if when_stale is not None:
        if not re.search(rf"^{when_stale} .*STALE$", board, re.MULTILINE):
            return False
        ok_wanted = team_size - 1
    return len(re.findall(r"^[0-9]+ .* ok$", board, re.MULTILINE)) == ok_wanted


class Board:
    """unik_status in a tmux pane of its own server (socket DIR/tmux.sock)."""

    def __init__(self, out, env):
        self.socket, self.env = str(out / "tmux.sock"), env
        subprocess.run(["tmux", "-S", self.socket, "new-session", "-d", "-x", BOARD_SIZE[0], "-y", BOARD_SIZE[1],
                        f"{ROOT / 'scripts' / 'run'} unik_status; sleep 60"], env=env, check=True)

    def text(self):
        run = subprocess.run(["tmux", "-S", self.socket, "capture-pane", "-p", "-t", "0"], env=self.env,
                             capture_output=True, text=True)
        return run.stdout if run.returncode == 0 else ""

    def close(self):
        subprocess.run(["tmux", "-S", self.socket, "kill-server"], env=self.env, stderr=subprocess.DEVNULL)


def main(argv):
    args = parse_args(argv)
    out = Path(args.out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        log(f"error: cannot create {out}: {e}")
        return 1
    out = out.resolve()
    try:
        env = unik_env(dict(os.environ))
    except RuntimeError as e:
        log(f"error: {e}")
        return 1
    env.update(ROS_MASTER_URI=f"http://127.0.0.1:{MASTER_PORT}", ROS_IP="127.0.0.1", ROS_HOME=str(out / "ros_home"),
               ROSCONSOLE_STDOUT_LINE_BUFFERED="1")
    env.pop("ROS_HOSTNAME", None)
    with Supervisor() as sup:
        try:
            display = Display(sup, out, virtual=args.headless)
        except RuntimeError as e:
            log(f"error: {e}")
            return 1
        launch = sup.start("ground_station.launch", [
            "roslaunch", "-p", str(MASTER_PORT), "--screen", str(ROOT / "launch" / "ground_station.launch"),
            f"team_size:={args.team_size}", f"team_key:={args.key}", f"mission:={args.mission}",
            f"grid:={flags.grid_text(args.grid)}", f"peer_stale_after:={args.stale_after:g}",
            f"observer_key:={args.observer_key or ''}", f"bridge_stats:={out / 'bridge.json'}",
            f"rviz_required:={'false' if args.screenshot else 'true'}"], out / "launch.txt", display.env(env))
        board = Board(out, env)
        try:
            return watch(args, sup, display, env, launch, board, out)
        finally:
            board.close()


def watch(args, sup, display, env, launch, board, out):
    if args.screenshot is None:
        log(f"RViz on {display.name}; the board: tmux -S {board.socket} attach; close RViz to stop")
        sup.wait_until(lambda: not launch.running(), "RViz closed")  # roslaunch ends with RViz (required)
        return 0
    rc = 0
    try:
        sup.wait_until(lambda: board_shows(board.text(), args.team_size, args.when_stale),
                       "the board showing " + (f"robot {args.when_stale} STALE and the others ok"
                                               if args.when_stale is not None else "every robot ok"),
                       timeout_s=args.wait, watch=[launch], poll_s=1.0)
        log("the board showed the event")
    except DeadlineMissed as e:
        log(f"{e}; capturing anyway")
        rc = 1
    except ProcessExited as e:
        log(f"error: {e}")
        return 1
    if not sup.pause(REDRAW_S):
        return 1
    error = display.screenshot(env, Path(args.screenshot).resolve())
    if error:
        log(f"error: no screenshot ({error})")
        rc = 1
    (out / "board.txt").write_text(board.text())
    return rc


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
