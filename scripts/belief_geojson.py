#!/usr/bin/env python3
"""Geo-referenced search results: a belief as GeoJSON (RFC 7946, WGS84 lon/lat).

Input: a demo's final_state.json (grid, posterior mean, robots' sensing
actions), a belief_final.csv (cell,mean,variance; then --grid WxH and
--cell-size are required), or a live unik_search/Belief on --topic (the
first one, or the latest after --duration seconds; needs a ROS master and
`source build/devel/setup.bash`; robot paths from the executives'
MissionState topics given to --paths). The grid's map frame (cell (0,0) spans
[0, cell_size)^2, x along the grid's x axis, y 90 deg counter-clockwise from
it) is placed on the Earth by its origin (the map frame's (0, 0) corner) at
--origin LAT,LON and the yaw of the grid's x axis from east (counter-clockwise
positive, degrees), on a local tangent plane (error below 1 cm per km of
grid on WGS84; grids of a few km). --utm ZONE{N|S},EASTING,NORTHING[,YAW_DEG]
gives the origin in UTM instead, YAW from UTM grid east; unik_geo (unik_core's
UTM projection) turns it into the latitude, longitude and true yaw.

Output: one Polygon per cell whose posterior mean is at least --threshold (or
in the belief's support), with properties cell, x, y, mean, variance; one
LineString per robot through the centres of the cells it sensed from, in
order (final_state.json only); loads as is in QGIS or ATAK.

usage: belief_geojson.py INPUT OUT.geojson (--origin LAT,LON[,YAW_DEG] | --utm ZONE{N|S},E,N[,YAW_DEG])
                         [--threshold 0.5] [--grid WxH --cell-size M]
       belief_geojson.py OUT.geojson --topic /team/belief [--paths /robot_0/mission_state,...]
                         [--duration S] [--timeout S] (--origin ... | --utm ...)
"""
import argparse
import csv
import time
import json
import math
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from unik_harness import flags  # noqa: E402
from unik_harness.flags import unik_geo_path  # noqa: E402,F401 (the tests find unik_geo by it)

# WGS84 metres per degree at latitude phi (series of the meridian and
# parallel arc lengths; error < 1e-3 relative).
def metres_per_degree(lat_deg):
    phi = math.radians(lat_deg)
    per_lat = 111132.954 - 559.822 * math.cos(2 * phi) + 1.175 * math.cos(4 * phi)
    per_lon = 111412.84 * math.cos(phi) - 93.5 * math.cos(3 * phi) + 0.118 * math.cos(5 * phi)
    return per_lat, per_lon


class GeoFrame:
    """map frame [m] -> (lon, lat) [deg]."""

    def __init__(self, lat_deg, lon_deg, yaw_deg):
        flags.check_lat_lon(lat_deg, lon_deg)
        self.lat, self.lon = lat_deg, lon_deg
        self.cos, self.sin = math.cos(math.radians(yaw_deg)), math.sin(math.radians(yaw_deg))
        self.per_lat, self.per_lon = metres_per_degree(lat_deg)

    def lonlat(self, x_m, y_m):
        east = self.cos * x_m - self.sin * y_m
        north = self.sin * x_m + self.cos * y_m
        return [self.lon + east / self.per_lon, self.lat + north / self.per_lat]


def cell_polygon(frame, cell, width, size):
    x, y = cell % width, cell // width
    corners = [(x, y), (x + 1, y), (x + 1, y + 1), (x, y + 1), (x, y)]  # counter-clockwise (RFC 7946)
    return [[frame.lonlat(cx * size, cy * size) for cx, cy in corners]]


def cell_centre(frame, cell, width, size):
    return frame.lonlat((cell % width + 0.5) * size, (cell // width + 0.5) * size)


def load(path, grid, cell_size):
    if path.endswith(".json"):
        with open(path) as f:
            state = json.load(f)
        if "grid" not in state or "mean" not in state:
            raise ValueError(f"{path} has no grid or mean (was the run cut short?)")
        g = state["grid"]
        return (int(g["width"]), int(g["height"]), float(g["cell_size"]), [float(v) for v in state["mean"]],
                [float(v) for v in state.get("variance", [])], set(state.get("support", [])),
                state.get("robots", []))
    if not grid or not cell_size:
        raise ValueError("a CSV belief needs --grid WxH and --cell-size")
    width, height = (int(v) for v in grid.split("x"))
    mean, variance = [0.0] * (width * height), [0.0] * (width * height)
    with open(path) as f:
        for row in csv.DictReader(f):
            cell = int(row["cell"])
            if not 0 <= cell < width * height:
                raise ValueError(f"{path}: cell {cell} is off the {grid} grid")
            mean[cell], variance[cell] = float(row["mean"]), float(row["variance"])
    return width, height, float(cell_size), mean, variance, set(), []


def from_belief_message(msg):
    """A unik_search/Belief (any object with its fields) as load() returns a belief."""
    width, height, size = int(msg.grid.width), int(msg.grid.height), float(msg.grid.cell_size)
    if width < 1 or height < 1 or not size > 0.0 or not math.isfinite(size):
        raise ValueError(f"the Belief's grid {width}x{height} of {size} m cells is not a grid")
    mean, variance = [float(v) for v in msg.mean], [float(v) for v in msg.variance]
    if len(variance) not in (0, len(mean)):
        raise ValueError(f"the Belief has {len(mean)} means but {len(variance)} variances")
    support = {int(c) for c in msg.support}
    if any(not 0 <= c < width * height for c in support):
        raise ValueError(f"the Belief's support has a cell off the {width}x{height} grid")
    return width, height, size, mean, variance, support, []


def path_from_mission_state(msg):
    """A unik_search/MissionState's sensed actions as a robot path of to_geojson."""
    return {"id": int(msg.robot_id), "start_cell": -1, "actions": [{"cell": int(a.cell)} for a in msg.sensed]}


def receive_belief(topic, duration_s, timeout_s, path_topics=()):
    """The first Belief on `topic` (duration 0), or the latest after
    duration_s, with the robots' paths from the latest MissionState on each
    of path_topics (waited for up to 2 s more; one that sent none is left
    out with a warning)."""
    try:
        import rosgraph
        import rospy
        from unik_search.msg import Belief, MissionState
    except ImportError as e:
        raise ValueError(f"--topic needs rospy and unik_search's messages ({e}): source build/devel/setup.bash")
    if not rosgraph.is_master_online():
        raise ValueError(f"--topic: no ROS master answers at {rosgraph.get_master_uri()}")
    rospy.init_node("belief_geojson", anonymous=True, disable_signals=True)
    latest = []
    states = {}
    sub = rospy.Subscriber(topic, Belief, lambda m: latest.append(m), queue_size=10)
    path_subs = [rospy.Subscriber(t, MissionState, lambda m, t=t: states.__setitem__(t, m), queue_size=10)
                 for t in path_topics]
    start = time.monotonic()
    first = None
    while not rospy.is_shutdown():
        elapsed = time.monotonic() - start
        if latest and first is None:
            first = elapsed
        if latest and elapsed >= duration_s and (len(states) == len(path_topics) or elapsed >= first + 2.0):
            break
        if not latest and elapsed >= max(timeout_s, duration_s):
            publishers = sub.get_num_connections()
            sub.unregister()
            raise ValueError(f"no Belief on {topic} within {max(timeout_s, duration_s):g} s "
                             f"({publishers} publishers connected)")
        time.sleep(0.02)
    for s in [sub] + path_subs:
        s.unregister()
    for t in path_topics:
        if t not in states:
            print(f"belief_geojson.py: warning: no MissionState on {t}: its robot's path is left out", file=sys.stderr)
    width, height, size, mean, variance, support, _ = from_belief_message(latest[-1])
    robots = [path_from_mission_state(states[t]) for t in path_topics if t in states]
    return width, height, size, mean, variance, support, robots


def to_geojson(width, height, size, mean, variance, support, robots, frame, threshold):
    if len(mean) != width * height:
        raise ValueError(f"the belief has {len(mean)} cells, the grid {width}x{height} = {width * height}")
    features = []
    for cell, m in enumerate(mean):
        if m < threshold and cell not in support:
            continue
        features.append({
            "type": "Feature",
            "geometry": {"type": "Polygon", "coordinates": cell_polygon(frame, cell, width, size)},
            "properties": {"kind": "cell", "cell": cell, "x": cell % width, "y": cell // width, "mean": m,
                           "variance": variance[cell] if cell < len(variance) else None,
                           "in_support": cell in support},
        })
    for robot in robots:
        cells = [a["cell"] for a in robot.get("actions", [])]
        if robot.get("start_cell", -1) >= 0:
            cells = [robot["start_cell"]] + cells
        if len(cells) < 2:
            continue
        features.append({
            "type": "Feature",
            "geometry": {"type": "LineString", "coordinates": [cell_centre(frame, c, width, size) for c in cells]},
            "properties": {"kind": "path", "robot": robot["id"], "actions": len(robot.get("actions", []))},
        })
    return {"type": "FeatureCollection", "features": features}


def parse_origin(args):
    """LAT, LON, YAW_DEG of --origin or --utm (ValueError naming what is wrong)."""
    return flags.utm_origin(args.utm) if args.utm else flags.origin(args.origin)


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("paths", nargs="*", metavar="INPUT OUT.geojson", help="INPUT and OUT (with --topic: OUT)")
    parser.add_argument("--check-origin", action="store_true",
                        help="only check --origin / --utm and print LAT,LON,YAW_DEG (exit 0, or 2 naming the "
                             "problem): scripts/demo checks its origin so before it starts anything")
    where = parser.add_mutually_exclusive_group(required=True)
    where.add_argument("--origin", help="LAT,LON[,YAW_DEG] of the map frame's (0, 0) corner")
    where.add_argument("--utm", help="ZONE{N|S},EASTING,NORTHING[,YAW_DEG from UTM grid east] of that corner")
    parser.add_argument("--threshold", type=float, default=0.5, help="cells with a posterior mean at least this")
    parser.add_argument("--grid", help="WxH (CSV input)")
    parser.add_argument("--cell-size", type=float, help="[m] (CSV input)")
    parser.add_argument("--topic", help="a live unik_search/Belief topic instead of INPUT")
    parser.add_argument("--paths", dest="path_topics", help="--topic: comma-separated MissionState topics (executive_node's) for the paths")
    parser.add_argument("--duration", type=float, default=0.0, help="[s] --topic: keep the latest for this long")
    parser.add_argument("--timeout", type=float, default=10.0, help="[s] --topic: wait this long for the first")
    args = parser.parse_args(argv)
    if args.check_origin:
        try:
            lat, lon, yaw = parse_origin(args)
            GeoFrame(lat, lon, yaw)
        except ValueError as e:
            print(f"belief_geojson.py: {e}", file=sys.stderr)
            return 2
        print(f"{lat:.9f},{lon:.9f},{yaw:.6f}")
        return 0
    if len(args.paths) != (1 if args.topic else 2):
        print("belief_geojson.py: give INPUT OUT.geojson, or OUT.geojson with --topic", file=sys.stderr)
        return 2
    if args.path_topics and not args.topic:
        print("belief_geojson.py: --paths needs --topic (a file brings its own paths)", file=sys.stderr)
        return 2
    if not (math.isfinite(args.duration) and math.isfinite(args.timeout)) or args.duration < 0 or args.timeout <= 0:
        print("belief_geojson.py: --duration must be >= 0 and --timeout > 0 [s]", file=sys.stderr)
        return 2
    try:
        frame = GeoFrame(*parse_origin(args))
        if args.topic:
            path_topics = [t for t in (args.path_topics or "").split(",") if t]
            belief = receive_belief(args.topic, args.duration, args.timeout, path_topics)
        else:
            belief = load(args.paths[0], args.grid, args.cell_size)
        collection = to_geojson(*belief, frame, args.threshold)
    except (OSError, ValueError, KeyError) as e:
        print(f"belief_geojson.py: {e}", file=sys.stderr)
        return 2
    with open(args.paths[-1], "w") as f:
        json.dump(collection, f)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
