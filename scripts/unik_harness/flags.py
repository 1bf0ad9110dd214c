"""One parser per kind of command-line value, shared by scripts/demo,
scripts/field_test and scripts/belief_geojson.py: integers and
probabilities in a range, a grid WxH with the tool's own limits, a sensor
by name or file, cell lists, and a map origin (LAT,LON[,YAW] or UTM).

Each parser is an argparse `type=` (it raises argparse.ArgumentTypeError,
which argparse reports as "argument --FLAG: MESSAGE" and exit 2) or, for
checks that need two flags, a function raising UsageError with the message
the tool prints before its usage."""
import argparse
import math
import os
import re
import subprocess
from collections import namedtuple
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SENSOR_DIR = ROOT / "config" / "sensor"

Grid = namedtuple("Grid", "width height")
# name: the name given, or the file's absolute path (what a launch file's
# sensor:= takes); path: the YAML file, None for a sensor that is no file.
Sensor = namedtuple("Sensor", "name path")


class UsageError(ValueError):
    """A bad argument (the message names the flag); the tools exit 2."""


def integer(lo, hi):
    """An integer in [lo, hi] (decimal digits, a leading '-' only when lo < 0)."""
    def parse(text):
        if not re.fullmatch(r"-?[0-9]{1,19}", text or "") or (text.startswith("-") and lo >= 0):
            raise argparse.ArgumentTypeError(f"'{text}' is not an integer in [{lo}, {hi}]")
        value = int(text, 10)
        if not lo <= value <= hi:
            raise argparse.ArgumentTypeError(f"{value} is outside [{lo}, {hi}]")
        return value
    return parse


def number(lo, hi, hi_open=False, unit=""):
    """A finite decimal number in [lo, hi] (or [lo, hi) with hi_open)."""
    interval = f"[{lo:g}, {hi:g}{')' if hi_open else ']'}"

    def parse(text):
        try:
            value = float(text)
        except (TypeError, ValueError):
            value = math.nan
        if not math.isfinite(value) or value < lo or value > hi or (hi_open and value >= hi):
            raise argparse.ArgumentTypeError(f"'{text}' is not a number{unit} in {interval}")
        return value
    return parse


probability = number(0.0, 1.0)


def existing_file(text):
    """A path to a file that exists (returned as given)."""
    if not Path(text).is_file():
        raise argparse.ArgumentTypeError(f"'{text}' is not a file")
    return text


def grid(max_side, max_cells=None):
    """WxH cells, each side 1..max_side (and at most max_cells in all)."""
    def parse(text):
        match = re.fullmatch(r"([0-9]{1,7})x([0-9]{1,7})", text or "")
        if not match:
            raise argparse.ArgumentTypeError(f"'{text}' is not WxH (e.g. 16x16)")
        g = Grid(int(match.group(1)), int(match.group(2)))
        if not (1 <= g.width <= max_side and 1 <= g.height <= max_side):
            raise argparse.ArgumentTypeError(f"each side must be in [1, {max_side}], got {text}")
        if max_cells is not None and g.width * g.height > max_cells:
            raise argparse.ArgumentTypeError(f"{text} is {g.width * g.height} cells, more than {max_cells}")
        return g
    return parse


def grid_text(g):
    return f"{g.width}x{g.height}"


def sensor(names, extra=()):
    """A sensor model: a name of config/sensor/ among `names` (its file), a
    name in `extra` (a sensor that is no file: the demo's camera; path None),
    or the path of a YAML file."""
    def parse(text):
        if text in extra:
            return Sensor(text, None)
        if text in names:
            return Sensor(text, str(SENSOR_DIR / f"{text}.yaml"))
        if text.endswith(".yaml") and Path(text).is_file():  # the launch files tell a file by .yaml
            return Sensor(str(Path(text).resolve()), str(Path(text).resolve()))
        choices = ", ".join(list(names) + list(extra))
        raise argparse.ArgumentTypeError(f"'{text}' is not a sensor name ({choices}) nor a YAML file")
    return parse


def cells(text):
    """Comma-separated cell indices y * width + x ('' : none)."""
    if text == "":
        return []
    if not re.fullmatch(r"[0-9]{1,7}(,[0-9]{1,7})*", text):
        raise argparse.ArgumentTypeError(f"'{text}' is not comma-separated cell indices")
    return [int(c) for c in text.split(",")]


def check_cells(flag, values, g):
    """UsageError naming the first cell of `values` off grid g."""
    for c in values:
        if c >= g.width * g.height:
            raise UsageError(f"{flag}: cell {c} is off the {grid_text(g)} grid (0..{g.width * g.height - 1})")


def check_lat_lon(lat_deg, lon_deg):
    """ValueError unless lat, lon [deg] lie on the Earth (poles excluded: no east there)."""
    if not (-90.0 < lat_deg < 90.0) or not (-180.0 <= lon_deg <= 180.0):
        raise ValueError(f"origin {lat_deg},{lon_deg} is not a latitude in (-90, 90) and longitude in [-180, 180]")


def origin(text):
    """LAT, LON, YAW_DEG of 'LAT,LON[,YAW_DEG]' (ValueError naming what is wrong)."""
    try:
        parts = [float(v) for v in text.split(",")]
        if len(parts) not in (2, 3) or not all(math.isfinite(p) for p in parts):
            raise ValueError
    except ValueError:
        raise ValueError(f"--origin '{text}' is not LAT,LON[,YAW_DEG]") from None
    check_lat_lon(parts[0], parts[1])
    return parts[0], parts[1], parts[2] if len(parts) == 3 else 0.0


def unik_geo_path():
    if os.environ.get("UNIK_GEO"):
        return os.environ["UNIK_GEO"]
    build = Path(os.environ.get("UNIK_BUILD", ROOT / "build"))
    return str(build / "devel" / "lib" / "unik_search" / "unik_geo")


def utm_origin(text):
    """LAT, LON, YAW_DEG (from true east) of 'ZONE{N|S},EASTING,NORTHING[,YAW_DEG]', by unik_geo
    (unik_core's UTM projection); ValueError naming what is wrong."""
    exe = unik_geo_path()
    if not os.access(exe, os.X_OK):
        raise ValueError(f"--utm needs unik_geo, not found at {exe}: run scripts/build or set UNIK_GEO")
    run = subprocess.run([exe, "--utm", text], capture_output=True, text=True)
    if run.returncode != 0:
        raise ValueError(run.stderr.splitlines()[0] if run.stderr else f"unik_geo failed ({run.returncode})")
    lat, lon, yaw = (float(v) for v in run.stdout.strip().split(","))
    check_lat_lon(lat, lon)
    return lat, lon, yaw


def geo_origin(origin_text=None, utm_text=None):
    """The map origin of --origin or --utm (one of them) as LAT, LON, YAW_DEG;
    UsageError "--FLAG TEXT: problem"."""
    flag, text = ("--utm", utm_text) if utm_text else ("--origin", origin_text)
    try:
        return utm_origin(text) if utm_text else origin(text)
    except ValueError as e:
        problem = str(e)
        raise UsageError(problem if problem.startswith(f"{flag} ") else f"{flag} {text}: {problem}") from None


class HelpFormatter(argparse.RawDescriptionHelpFormatter):
    """--help that gives every default set ("(default: X)"), except where the
    help text states it already; description and epilog as written."""

    def _get_help_string(self, action):
        text = action.help or ""
        unset = action.default is None or action.default is False or action.default in ("", [], argparse.SUPPRESS)
        if unset or "default" in text:
            return text
        return text + " (default: %(default)s)"
