#!/usr/bin/env python3
"""scripts/demo: the simulated team search in ROS. Starts a private ROS
master, launches sim_team.launch (world + J robots + an observer) or
sim_base_team.launch (--base sim), prints progress (demo_monitor_node), and
stops when the team's belief recovers every target or the budget is spent;
then writes the plot, the GeoJSON and the summary. Sets up and builds what
is missing first. --rviz shows the team in RViz with the ground station's
view (team_view_node, launch/rviz/ground_station.rviz)."""
import argparse
import datetime
import os
import signal
import socket
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from unik_harness import flags  # noqa: E402
from unik_harness.env import unik_env  # noqa: E402
from unik_harness.supervise import DeadlineMissed, ProcessExited, Supervisor  # noqa: E402
from unik_harness.view import RVIZ_START_S, Display  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
PYTHON = "/usr/bin/python3"  # catkin's interpreter (scripts/common.sh)
NODES = ("world_node", "estimator_node", "planner_node", "demo_monitor_node", "detector_node", "executive_node",
         "sim_base_node", "team_view_node")
CALIBRATED_INPUTS = ("960x544", "1280x736")
# The camera: one YOLO run per measurement (0.2-0.5 s on 2 cores), a smaller search by default.
DEFAULTS = {"agents": 4, "targets": 5, "grid": flags.Grid(16, 16), "max_measurements": 800}
CAMERA_DEFAULTS = {"agents": 2, "targets": 3, "grid": flags.Grid(8, 8), "max_measurements": 300,
                   "detector_input": "1280x736"}
MASTER_START_S = 30.0  # [s] for roscore to answer, about 10x its start under load

EPILOG = """\
Writes DIR/summary.json ({"recovered", "measurements", "measurements_per_robot",
"agents", "targets", "seed", "wall_s", "stop_at", "declared", "declaring_robot",
"measurements_at_declaration", "correct_at_declaration"}; --base sim adds "arrivals",
"goals_aborted", "goals_rejected", "goals_timed_out", "unreachable_cells",
"unreachable_cells_per_robot", "executives_heard"), DIR/belief.png (final
belief, robot paths, last fields of view, true targets), DIR/final_state.json
(the data of the plot), DIR/belief.geojson (cells with posterior mean >= 0.5
and the robots' paths in WGS84, scripts/belief_geojson.py) and DIR/logs/.
Exit status: 0 all targets recovered (--stop-at declaration: a robot declared
the search complete and was right), 1 not (or the run failed), 2 bad arguments.

Environment: UNIK_DEMO_ROBOT_CONFIG=FILE runs the robots with another
config/robot/ file (e.g. nats.yaml); UNIK_DEMO_PORT=N puts the private ROS
master on port N (it must be free)."""


def log(message):
    print(f"[unik] {message}", file=sys.stderr, flush=True)


def parser():
    p = argparse.ArgumentParser(prog="scripts/demo", description=__doc__.split("\n\n")[0], epilog=EPILOG,
                                formatter_class=flags.HelpFormatter)
    a = p.add_argument
    a("--agents", metavar="J", type=flags.integer(1, 64), help="robots in the team, 1..64 (default: 4; camera: 2)")
    a("--targets", metavar="K", type=flags.integer(0, 4096),
      help="targets on the grid (unknown to the robots), 0..W*H (default: 5; camera: 3)")
    a("--grid", metavar="WxH", type=flags.grid(64),
      help="grid size in cells, each side 1..64 (default: 16x16; camera: 8x8)")
    a("--seed", metavar="S", type=flags.integer(0, 2147483647), default=7,
      help="seed of world, start cells, sensing and planning, 0..2147483647")
    a("--max-measurements", metavar="T", type=flags.integer(1, 10000000),
      help="the team's measurement budget, 1..10000000 (default: 800; camera: 300)")
    a("--sensor", metavar="NAME|FILE", type=flags.sensor(("paper", "precise", "camera")), default="paper",
      help="paper or precise (or a YAML file): world_node simulates that sensor model "
           "(config/sensor/NAME.yaml); camera: the world renders each robot's RGB-D view and the robot's "
           "detector_node (YOLOv3-tiny) measures it")
    a("--detector-input", metavar="WxH",
      help="camera: YOLO input, 1280x736 or 960x544 (the calibrated sizes; 960x544 takes half the time per "
           "frame and sees people to 2 cells instead of 3.5) (default: 1280x736)")
    a("--base", choices=("world", "sim"), default="world",
      help="world: world_node moves the robots and senses, in lockstep (deterministic for a seed); sim: the "
           "real-robot path, free-running on the wall clock: per robot executive_node sends move_base goals "
           "to sim_base_node, which drives, publishes tf and senses on request (launch/sim_base_team.launch; "
           "with --sensor camera it renders the camera there and the robot's triggered detector_node measures)")
    a("--blocked", metavar="CELLS", type=flags.cells,
      help="sim: comma-separated cells y * width + x that no base can reach (goals into them are aborted)")
    a("--abort-probability", metavar="P", type=flags.probability,
      help="sim: each goal is aborted on the way with probability P in [0, 1] (default: 0)")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--origin", metavar="LAT,LON[,YAW]",
                       help="where the grid's map origin (corner of cell 0) lies on the Earth and the yaw of its "
                            "x axis from east [deg, CCW], for DIR/belief.geojson (default: 0,0,0: a placeholder, "
                            "set it for a real site)")
    where.add_argument("--utm", metavar="Z{N|S},E,N[,YAW]",
                       help="the same origin in UTM: zone, hemisphere (not a latitude band), easting, northing "
                            "[m], yaw from UTM grid east [deg] (scripts/run unik_geo)")
    a("--tiles", choices=("on", "off"),
      help="camera: far sight, the detectors also run on enlarged tiles of the horizon band (people 2-5 cells "
           "away); the filters assume the tiled calibration (default: on)")
    a("--trees", metavar="D", type=flags.integer(0, 2000),
      help="camera: trees per hectare in the rendered world, 0..2000, with bushes, rocks and posts, placed by "
           "the seed (default: 0)")
    a("--terrain", metavar="A", type=flags.number(0.0, 0.9, hi_open=True, unit=" of metres"),
      help="camera: the rendered ground undulates within +-A m by the seed, A in [0, 0.9) (half the camera "
           "height) (default: 0)")
    a("--stop-at", choices=("declaration", "recovery"), default="declaration",
      help="declaration: the run ends when the first robot's own belief declares the search complete "
           "(P(done) >= 1 - mission/declare_delta, docs/declaration.md), judged right or wrong by the ground "
           "truth the robots never see; recovery: when the team's belief recovers every target (the simulator's "
           "view)")
    a("--out", metavar="DIR", type=nonempty("--out needs a folder"),
      help="output folder (default: results/demo-<date>-<time>)")
    a("--bag", action="store_true", help="also record DIR/run.bag (rosbag)")
    a("--rviz", action="store_true",
      help="open RViz on the running team with the ground station's view (launch/rviz/ground_station.rviz: "
           "the team belief's heat map, robot paths, fields of view, likely targets); on $DISPLAY, or on a "
           "virtual screen (Xvfb) without one; on a display the demo stops once RViz is closed")
    a("--screenshot", metavar="FILE",
      help="--rviz: on a virtual screen (Xvfb, even with $DISPLAY set), write FILE (PNG of the screen) once "
           "the search has ended and RViz has drawn it, then stop")
    return p


def nonempty(message):
    def parse(text):
        if not text:
            raise argparse.ArgumentTypeError(message)
        return text
    return parse


def parse_args(argv):
    """The arguments with the camera's defaults and every check across flags (exit 2 on a bad one)."""
    p = parser()
    args = p.parse_args(argv)
    camera = args.sensor.name == "camera"
    if not camera:
        if args.detector_input is not None:
            p.error("--detector-input needs --sensor camera")
        if args.tiles is not None or args.trees is not None or args.terrain is not None:
            p.error("--tiles, --trees and --terrain need --sensor camera")
    for name, value in {**DEFAULTS, **(CAMERA_DEFAULTS if camera else {})}.items():
        if getattr(args, name) is None:
            setattr(args, name, value)
    if camera and args.detector_input not in CALIBRATED_INPUTS:
        p.error(f"--detector-input: '{args.detector_input}' is not a calibrated size (960x544 or 1280x736)")
    cells = args.grid.width * args.grid.height
    if args.targets > cells:
        p.error(f"--targets: {args.targets} targets do not fit on {args.grid.width} x {args.grid.height} cells")
    if args.base == "world" and (args.blocked is not None or args.abort_probability is not None):
        p.error("--blocked and --abort-probability need --base sim")
    if args.base == "sim" and (args.tiles is not None or args.trees is not None or args.terrain is not None):
        p.error("--tiles, --trees and --terrain need --base world")
    try:
        flags.check_cells("--blocked", args.blocked or [], args.grid)
    except flags.UsageError as e:
        p.error(str(e))
    if args.abort_probability is None and args.base == "sim":
        args.abort_probability = 0.0
    # The origin, checked by the code that will place belief.geojson (--utm
    # once unik_geo is built), before anything starts.
    if args.origin is not None:
        try:
            flags.geo_origin(args.origin)
        except flags.UsageError as e:
            p.error(str(e))
    if args.screenshot is not None and not args.rviz:
        p.error("--screenshot needs --rviz")
    args.parser = p
    return args


def build_if_missing(env):
    """A fresh clone: scripts/setup and scripts/build when a node or the devel space is missing."""
    build = Path(env.get("UNIK_BUILD", ROOT / "build"))
    lib = build / "devel" / "lib" / "unik_search"
    if all(os.access(lib / exe, os.X_OK) for exe in NODES) and (build / "devel" / "setup.bash").is_file():
        return True
    log("building unik_search first (scripts/setup, scripts/build)")
    for step in ("setup", "build"):
        if subprocess.run([str(ROOT / "scripts" / step)], env=env).returncode != 0:
            log(f"error: scripts/{step} failed")
            return False
    return True


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def port_free(port):
    try:
        with socket.socket() as s:
            s.bind(("127.0.0.1", port))
        return True
    except OSError:
        return False


def robot_config():
    """UNIK_DEMO_ROBOT_CONFIG: a file, or a name in config/robot/ (default.yaml); None when absent."""
    given = os.environ.get("UNIK_DEMO_ROBOT_CONFIG")
    if not given:
        return ROOT / "config" / "robot" / "default.yaml"
    for candidate in (Path(given), ROOT / "config" / "robot" / given):
        if candidate.is_file():
            return candidate.resolve()
    return None


def bag_topics(agents):
    topics = ["/team/belief", "/team_measurements", "/ground_truth", "/ground_truth_markers", "/robot_markers", "/tf",
              "/tf_static", "/rosout_agg"]
    for j in range(agents):
        topics += [f"/robot_{j}/{t}" for t in ("measurements", "action", "robot_state", "belief", "mission_state")]
    return topics


def team_launch(args, config, start_delay):
    """roslaunch of the team (full paths: a build shared by checkouts lists the package twice)."""
    common = [f"agents:={args.agents}", f"targets:={args.targets}", f"grid:={flags.grid_text(args.grid)}",
              f"seed:={args.seed}", f"robot_config:={config}", f"sensor:={args.sensor.name}"]
    camera = [f"detector_input:={args.detector_input}"] if args.sensor.name == "camera" else []
    if args.base == "sim":
        blocked = ",".join(str(c) for c in args.blocked or [])
        return ["roslaunch", str(ROOT / "launch" / "sim_base_team.launch"), *common, f"blocked:={blocked}",
                f"abort_probability:={args.abort_probability:g}", *camera]
    world = [f"max_measurements:={args.max_measurements}", f"start_delay:={start_delay}"]
    if args.tiles is not None:
        camera.append(f"detector_tiles:={'true' if args.tiles == 'on' else 'false'}")
    if args.trees is not None:
        camera.append(f"trees:={args.trees}")
    if args.terrain is not None:
        camera.append(f"terrain:={args.terrain:g}")
    return ["roslaunch", str(ROOT / "launch" / "sim_team.launch"), *common, *world, *camera]


def view_launch(args, config):
    sensor = args.sensor.path  # the view reads the field of view from it (config/sensor/camera.yaml too)
    return ["roslaunch", str(ROOT / "launch" / "include" / "team_view.launch"), f"team_size:={args.agents}",
            f"grid_width:={args.grid.width}", f"grid_height:={args.grid.height}", f"config:={config}",
            f"sensor:={sensor}", "rviz_required:=true"]


def main(argv):
    args = parse_args(argv)
    base_env = dict(os.environ)
    if not build_if_missing(base_env):
        return 1
    try:
        env = unik_env(base_env)
    except RuntimeError as e:
        log(f"error: {e}")
        return 1
    # --utm, checked by unik_geo (built now), before anything starts.
    if args.utm:
        try:
            flags.geo_origin(None, args.utm)
        except flags.UsageError as e:
            args.parser.error(str(e))
    geo_args = ["--utm", args.utm] if args.utm else ["--origin", args.origin or "0,0,0"]
    if args.origin is None and args.utm is None:
        log("warning: no --origin or --utm: belief.geojson places the grid at 0,0 (a placeholder in the Gulf of "
            "Guinea)")
    config = robot_config()
    if config is None:
        log(f"error: UNIK_DEMO_ROBOT_CONFIG: no file {os.environ['UNIK_DEMO_ROBOT_CONFIG']}")
        return 1
    out = Path(args.out or ROOT / "results" / f"demo-{datetime.datetime.now():%Y%m%d-%H%M%S}")
    try:
        (out / "logs").mkdir(parents=True, exist_ok=True)
    except OSError as e:
        log(f"error: cannot create {out}: {e}")
        return 1
    out = out.resolve()
    for name in ("summary.json", "final_state.json", "belief.png", "run.bag"):
        (out / name).unlink(missing_ok=True)

    # A private master on loopback, logs in DIR, nothing in ~/.ros. UNIK_DEMO_PORT
    # picks the port (tests do); it must be free, never someone else's master.
    port_text = os.environ.get("UNIK_DEMO_PORT") or str(free_port())
    if not port_text.isdigit() or not 0 < int(port_text) < 65536 or not port_free(int(port_text)):
        log(f"error: port {port_text} for the ROS master is not free (UNIK_DEMO_PORT)")
        return 1
    port = int(port_text)
    env.update(ROS_MASTER_URI=f"http://127.0.0.1:{port}", ROS_IP="127.0.0.1", ROS_HOME=str(out / "logs" / "ros_home"),
               ROS_LOG_DIR=str(out / "logs"))
    env.pop("ROS_HOSTNAME", None)
    # A signal only counts: the demo stops in its own order (the monitor writes what it has).
    with Supervisor(raise_on_signal=False) as sup:
        return run(args, sup, env, out, port, config, geo_args)


def run(args, sup, env, out, port, config, geo_args):
    logs = out / "logs"
    log(f"ROS master on {env['ROS_MASTER_URI']}, logs in {logs}")
    master = sup.start("roscore", ["roscore", "-p", str(port)], logs / "roscore.log", env)

    def master_up():
        return subprocess.run(["rosparam", "get", "/run_id"], env=env, stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL).returncode == 0
    try:
        if not sup.wait_until(master_up, "the ROS master answering", timeout_s=MASTER_START_S, watch=[master]):
            return 1
    except ProcessExited:
        log(f"error: roscore exited (see {logs / 'roscore.log'})")
        return 1
    except DeadlineMissed as e:
        log(f"error: the ROS master did not come up ({e})")
        return 1

    start_delay = 0.0
    if args.bag:
        sup.start("rosbag", ["rosbag", "record", "-O", str(out / "run.bag"), *bag_topics(args.agents)],
                  logs / "rosbag.log", env)
        start_delay = 2.0  # lets rosbag subscribe before the first measurement
    display = view = None
    if args.rviz:
        try:
            display = Display(sup, out / "logs", virtual=args.screenshot is not None)
        except RuntimeError as e:
            log(f"error: {e}")
            return 1
        view = sup.start("team view", view_launch(args, config), logs / "rviz.log", display.env(env))
        log(f"RViz on {display.name}{' (Xvfb)' if display.virtual else ''} with the ground station's view")
        start_delay = max(start_delay, 2.0)  # lets the view subscribe before the first measurement

    far_sight = f", far sight {args.tiles or 'on'}" if args.sensor.name == "camera" else ""
    yolo = f" (YOLO input {args.detector_input})" if args.sensor.name == "camera" else ""
    grid = flags.grid_text(args.grid)
    log(f"launching {args.agents} robots on {grid} cells, {args.targets} targets, seed {args.seed}, budget "
        f"{args.max_measurements}, sensor {args.sensor.name}{yolo}{far_sight}, stops at the {args.stop_at}")
    if args.base == "sim":
        blocked = ",".join(str(c) for c in args.blocked or [])
        log(f"real-robot path: executive_node + sim_base_node per robot, free-running"
            f"{f', blocked cells {blocked}' if blocked else ''}, abort probability {args.abort_probability:g}")
    launch = sup.start("the team's roslaunch", team_launch(args, config, start_delay), logs / "roslaunch.log", env)
    lib = Path(env.get("UNIK_BUILD", ROOT / "build")) / "devel" / "lib" / "unik_search"
    monitor = sup.start("demo_monitor_node", [
        str(lib / "demo_monitor_node"), "__name:=demo_monitor", f"_agents:={args.agents}", f"_targets:={args.targets}",
        f"_seed:={args.seed}", f"_max_measurements:={args.max_measurements}", f"_out_dir:={out}",
        "_stall_timeout:=60.0", f"_mission_states:={'true' if args.base == 'sim' else 'false'}",
        f"_stop_at:={args.stop_at}"], None, env)

    failed = False
    try:
        # The search ends when the monitor does (recovered, budget, stall); it
        # reports the team's progress meanwhile.
        if not sup.wait_until(lambda: not monitor.running(), "the end of the search", watch=[launch]):
            log("interrupted: stopping")
            monitor.popen.send_signal(signal.SIGINT)
    except ProcessExited:
        failed = True
        log(f"error: the team's roslaunch exited early; its log follows ({logs / 'roslaunch.log'})")
        print("\n".join((logs / "roslaunch.log").read_text(errors="replace").splitlines()[-20:]), file=sys.stderr)
        monitor.popen.send_signal(signal.SIGINT)
    monitor_rc = monitor.popen.wait()
    if view is not None and not sup.interrupted and not failed:
        failed = not show(args, sup, env, display, view)
    sup.stop_all()
    write_outputs(args, env, out, geo_args)
    if sup.interrupted or failed:
        return 1
    return 0 if monitor_rc == 0 else 1


def show(args, sup, env, display, view):
    """--rviz after the search: the screenshot, or (on a display) until RViz is closed. False when it failed."""
    if not display.virtual:
        log("the search is over: close RViz (or Ctrl-C) to stop")
        sup.wait_until(lambda: not view.running(), "RViz closed")
        return True
    try:
        sup.wait_until(lambda: display.rviz_window(env), "RViz's window on the virtual screen",
                       timeout_s=RVIZ_START_S, watch=[view], poll_s=0.5)
    except DeadlineMissed as e:
        log(f"error: no screenshot: {e} (see {Path(view.log)})")
        return False
    except ProcessExited as e:
        log(f"error: no screenshot: {e}")
        return False
    # RViz redraws at 1 Hz (team_view_node republishes every second): 3 s
    # after the window shows, the last belief and markers are on it.
    if not sup.pause(3.0):
        return False
    shot = Path(args.screenshot).resolve()
    error = display.screenshot(env, shot)
    if error:
        log(f"error: no screenshot ({error})")
        return False
    log(f"wrote {shot}")
    return True


def write_outputs(args, env, out, geo_args):
    """belief.png and belief.geojson from final_state.json, then the summary's line."""
    logs = out / "logs"
    if (out / "final_state.json").is_file():
        title = f"{args.agents} robots, {args.targets} targets, {flags.grid_text(args.grid)}, seed {args.seed}" + \
            (f", camera {args.detector_input}" if args.sensor.name == "camera" else "")
        for what, command, log_name in (
                ("belief.png", [str(ROOT / "scripts" / "plot_belief.py"), str(out / "final_state.json"),
                                str(out / "belief.png"), "--title", title,
                                "--blocked", ",".join(str(c) for c in args.blocked or [])], "plot.log"),
                ("belief.geojson", [str(ROOT / "scripts" / "belief_geojson.py"), str(out / "final_state.json"),
                                    str(out / "belief.geojson"), *geo_args], "geojson.log")):
            with open(logs / log_name, "w") as err:
                ok = subprocess.run([PYTHON, *command], env=env, stderr=err).returncode == 0
            if ok:
                log(f"wrote {out / what}" + (f" ({' '.join(geo_args)})" if what.endswith("geojson") else ""))
            else:
                lines = (logs / log_name).read_text(errors="replace").splitlines()
                log(f"warning: no {what} ({lines[-1] if lines else 'no message'})")
    if (out / "summary.json").is_file():
        log(f"wrote {out / 'summary.json'}: {(out / 'summary.json').read_text().strip()}")
    if args.bag and (out / "run.bag").is_file():
        log(f"wrote {out / 'run.bag'}")


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
