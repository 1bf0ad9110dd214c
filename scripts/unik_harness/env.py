"""The environment scripts/common.sh's unik_env sets up (the build's devel
space, ROS paths, the project's LCM, the generated Python types), for the
Python tools that start ROS and LCM processes: one definition, in bash."""
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def unik_env(base_env):
    """base_env plus what unik_env sets (a dict); RuntimeError with its message when it fails
    (no build, for one)."""
    run = subprocess.run(["bash", "-c", 'source "$0/scripts/common.sh" && unik_env && env -0', str(ROOT)],
                         env=base_env, capture_output=True)
    if run.returncode != 0:
        raise RuntimeError(run.stderr.decode(errors="replace").strip() or f"unik_env failed ({run.returncode})")
    return dict(item.split("=", 1) for item in run.stdout.decode(errors="replace").split("\0") if "=" in item)
