"""A mission's key material, made the way robots in the field get theirs
(scripts/run unik_keygen, docs/security.md): the team key (or a given one),
the mission authority's key pair (in the field it stays offline), the
mission file (a fresh id or a given one), a key pair per robot, the
ground station's observer key pair, the operator's key pair (it signs
operator commands), and the mission's roster of their public keys tagged
with the team key and signed by the authority."""
import subprocess
from collections import namedtuple
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

Keys = namedtuple("Keys", "team authority mission robots observer operator roster")


def keygen(*args, run=subprocess.run):
    """scripts/run unik_keygen ARGS (CalledProcessError on failure)."""
    run([str(ROOT / "scripts" / "run"), "unik_keygen", *[str(a) for a in args]], check=True,
        stdout=subprocess.DEVNULL)


def _fresh(path, *suffixes):
    for suffix in ("",) + suffixes:
        Path(f"{path}{suffix}").unlink(missing_ok=True)
    return path


def make_mission_keys(out, robots, team_key=None, mission_id=None, keygen=keygen):
    """Writes into `out`: team.key (unless team_key names one), authority.key{,.pub}, mission (id
    mission_id: 32 hex digits, or a fresh one), robot_<i>/robot.key{,.pub}
    for i < robots, observer.key{,.pub}, operator.key{,.pub} (operator 1) and
    roster. Returns Keys of their paths."""
    out = Path(out)
    if team_key is not None:
        team = Path(team_key).resolve()
    else:
        team = _fresh(out / "team.key")
        keygen("team", team)
    authority = _fresh(out / "authority.key", ".pub")
    keygen("authority", authority)
    mission = _fresh(out / "mission")
    keygen("mission", mission, "--authority", f"{authority}.pub", *(["--id", mission_id] if mission_id else []))
    robot_keys = []
    for i in range(robots):
        (out / f"robot_{i}").mkdir(parents=True, exist_ok=True)
        robot_keys.append(_fresh(out / f"robot_{i}" / "robot.key", ".pub"))
        keygen("robot", robot_keys[-1])
    # Every robot adds a receiver MAC for the ground station's observer key.
    observer = _fresh(out / "observer.key", ".pub")
    keygen("observer", observer)
    # Only the operator's key signs operator commands (robots refuse any other).
    operator = _fresh(out / "operator.key", ".pub")
    keygen("operator", operator)
    roster = _fresh(out / "roster")
    keygen("roster", roster, "--key", team, "--mission", mission, "--authority-key", authority,
           *[f"{i}={key}.pub" for i, key in enumerate(robot_keys)], "--observer", f"{observer}.pub",
           "--operator", f"{operator}.pub")
    return Keys(team, authority, mission, robot_keys, observer, operator, roster)
