"""RViz on a screen for the harness's tools (scripts/demo --rviz,
scripts/ground_station_view): $DISPLAY or a virtual screen (Xvfb) of our
own, whether RViz's window is up, and a screenshot of the whole screen."""
import os
import shutil
import subprocess
from pathlib import Path

SCREEN = "1400x900x24"  # the virtual screen (ground_station.rviz's window is 1400x900)
RVIZ_START_S = 60.0  # [s] for RViz's window to show (Xvfb, software rendering on a loaded machine)


class Display:
    """Where RViz draws: $DISPLAY, or (virtual, or no $DISPLAY) an Xvfb started
    under the supervisor `sup`, its log in log_dir/xvfb.log."""

    def __init__(self, sup, log_dir, virtual=False):
        self.virtual = virtual or not os.environ.get("DISPLAY")
        self.name = os.environ.get("DISPLAY", "")
        if not self.virtual:
            return
        if shutil.which("Xvfb") is None:
            raise RuntimeError("RViz without a display needs Xvfb (scripts/setup installs xvfb)")
        log = Path(log_dir) / "xvfb.log"
        read_fd, write_fd = os.pipe()
        self.xvfb = sup.start("Xvfb", ["Xvfb", "-displayfd", str(write_fd), "-screen", "0", SCREEN, "-nolisten",
                                       "tcp"], log, pass_fds=(write_fd,))
        os.close(write_fd)
        with os.fdopen(read_fd) as numbers:
            number = numbers.readline().strip()  # Xvfb writes it once it listens
        if not number.isdigit():
            raise RuntimeError(f"Xvfb did not start (see {log})")
        self.name = f":{number}"

    def env(self, env):
        """env with DISPLAY set to this screen."""
        return dict(env, DISPLAY=self.name)

    def rviz_window(self, env):
        """True when a window of RViz is on the screen."""
        run = subprocess.run(["xwininfo", "-root", "-tree"], env=self.env(env), capture_output=True, text=True)
        return run.returncode == 0 and "RViz" in run.stdout

    def screenshot(self, env, path):
        """Writes the whole screen to path (PNG); the error text, or None when written."""
        capture = subprocess.run(["import", "-window", "root", str(path)], env=self.env(env), capture_output=True,
                                 text=True)
        return None if capture.returncode == 0 else (capture.stderr.strip() or f"import exited {capture.returncode}")
