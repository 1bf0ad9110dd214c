"""LCM logs (durable measurement logs, team logs) read through the LCM types
the build generates (`lcm-gen --python`, build/lcmtypes/python/unik_lcm) and
upstream's lcm.EventLog: no byte offsets of our own, so a change of
lcmtypes/unik_measurement_t.lcm changes what is read, and a log of another
type version is refused by name instead of misread.

The modules come from scripts/common.sh's unik_env (PYTHONPATH); outside it,
paths() finds them under the repository's .deps and build folders."""
import os
import struct
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
# Boot epoch of the operator observations every robot makes from an
# operator's confirm/reject (operator_command.hpp kOperatorBootEpoch).
OPERATOR_BOOT_EPOCH = 1


class LogError(RuntimeError):
    """A log that cannot be read as what it claims (named in the message)."""


def paths():
    """The folders that hold upstream's lcm module and the generated types."""
    build = Path(os.environ.get("UNIK_BUILD", ROOT / "build"))
    return [ROOT / ".deps" / "lcm" / "python", build / "lcmtypes" / "python"]


def _import():
    for folder in paths():
        if folder.is_dir() and str(folder) not in sys.path:
            sys.path.append(str(folder))
    try:
        import lcm  # noqa: F401
        from unik_lcm import measurement_t  # noqa: F401
    except ImportError as err:
        raise LogError(f"the LCM Python modules are missing ({err}): run scripts/setup and scripts/build "
                       f"(looked in {', '.join(str(p) for p in paths())})") from err
    import lcm
    import unik_lcm
    return lcm, unik_lcm


def events(path):
    """(channel, utime [us], payload bytes) of every event in an LCM log; an
    absent file gives none. A damaged tail ends the log (as lcm.EventLog
    reads it)."""
    lcm, _ = _import()
    if not Path(path).exists():
        return
    log = lcm.EventLog(str(path), "r")
    try:
        for event in log:
            yield event.channel, event.timestamp, event.data
    finally:
        log.close()


def measurements(path, refused=None):
    """(channel, log utime [us], unik_lcm.measurement_t) of every measurement
    (channels ending in _MEAS) in an LCM log. A payload that is not a
    measurement of this build (another type fingerprint or version, cut
    short) raises LogError naming the log and the event, unless `refused` is
    a list: then its description is appended there and the event skipped
    (a team log holds whatever was on the channel, an adversary's too)."""
    _, unik_lcm = _import()
    for index, (channel, utime, data) in enumerate(events(path)):
        if not channel.endswith("_MEAS"):
            continue
        problem = None
        try:
            m = unik_lcm.measurement_t.decode(data)
            if m.version != unik_lcm.measurement_t.VERSION:
                problem = f"has measurement version {m.version}, this build reads {unik_lcm.measurement_t.VERSION}"
        except (ValueError, struct.error) as err:
            problem = (f"is not a unik_lcm.measurement_t of this build ({err}): a log of another version of "
                       f"lcmtypes/unik_measurement_t.lcm?")
        if problem is not None:
            if refused is None:
                raise LogError(f"{path}: event {index} on {channel} {problem}")
            refused.append(f"event {index} on {channel} {problem}")
            continue
        yield channel, utime, m


def measurement_keys(path, operator=False, refused=None):
    """(robot, boot epoch, sequence) of every measurement in the log, in log
    order; operator=True: only the operator observations (boot epoch 1),
    else only measurements taken by robots. `refused`: as measurements()."""
    return [(m.robot_id, m.boot_epoch, m.sequence) for _, _, m in measurements(path, refused)
            if (m.boot_epoch == OPERATOR_BOOT_EPOCH) == operator]


def own_measurements(path, robot):
    """[(log utime [us], action cell)] of `robot`'s own measurements in a log,
    in order (operator observations left out)."""
    return [(utime, m.action_cell) for _, utime, m in measurements(path)
            if m.robot_id == robot and m.boot_epoch != OPERATOR_BOOT_EPOCH]


def channels(path, prefix=""):
    """Channel of every event in the log whose channel starts with prefix."""
    return [channel for channel, _, _ in events(path) if channel.startswith(prefix)]
