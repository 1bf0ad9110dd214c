#!/usr/bin/env python3
"""Geo-referenced search results: a belief as GeoJSON (RFC 7946, WGS84 lon/lat).

Input: a demo's final_state.json (grid, posterior mean, robots' sensing
actions) or a belief_final.csv (cell,mean,variance; then --grid WxH and
--cell-size are required). The grid's map frame (cell (0,0) spans
[0, cell_size)^2, x along the grid's x axis, y 90 deg counter-clockwise from
it) is placed on the Earth by its origin (the map frame's (0, 0) corner) at
--origin LAT,LON and the yaw of the grid's x axis from east (counter-clockwise
positive, degrees), on a local tangent plane (error below 1 cm per km of
grid on WGS84; grids of a few km).

Output: one Polygon per cell whose posterior mean is at least --threshold (or
in the belief's support), with properties cell, x, y, mean, variance; one
LineString per robot through the centres of the cells it sensed from, in
order (final_state.json only); loads as is in QGIS or ATAK.

usage: belief_geojson.py INPUT OUT.geojson --origin LAT,LON[,YAW_DEG]
                         [--threshold 0.5] [--grid WxH --cell-size M]
"""
import argparse
import csv
import json
import math
import sys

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
        if not (-90.0 < lat_deg < 90.0) or not (-180.0 <= lon_deg <= 180.0):
            raise ValueError(f"origin {lat_deg},{lon_deg} is not a latitude in (-90, 90) and longitude in [-180, 180]")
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


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("input")
    parser.add_argument("output")
    parser.add_argument("--origin", required=True, help="LAT,LON[,YAW_DEG] of the map frame's (0, 0) corner")
    parser.add_argument("--threshold", type=float, default=0.5, help="cells with a posterior mean at least this")
    parser.add_argument("--grid", help="WxH (CSV input)")
    parser.add_argument("--cell-size", type=float, help="[m] (CSV input)")
    args = parser.parse_args(argv)
    try:
        parts = [float(v) for v in args.origin.split(",")]
        if len(parts) not in (2, 3) or not all(math.isfinite(p) for p in parts):
            raise ValueError
    except ValueError:
        print(f"belief_geojson.py: --origin '{args.origin}' is not LAT,LON[,YAW_DEG]", file=sys.stderr)
        return 2
    try:
        frame = GeoFrame(parts[0], parts[1], parts[2] if len(parts) == 3 else 0.0)
        width, height, size, mean, variance, support, robots = load(args.input, args.grid, args.cell_size)
        collection = to_geojson(width, height, size, mean, variance, support, robots, frame, args.threshold)
    except (OSError, ValueError, KeyError) as e:
        print(f"belief_geojson.py: {e}", file=sys.stderr)
        return 2
    with open(args.output, "w") as f:
        json.dump(collection, f)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
