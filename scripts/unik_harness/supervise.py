"""Process supervision for the harness's tools (scripts/demo, scripts/field_test
and unik_netns): every process starts in a process group of its own with its
output in a log, waits are on events (a condition, a process's exit) with a
deadline that names what was awaited, and everything started is stopped
(SIGINT, then SIGTERM, then SIGKILL to each group) on every way out: normal
return, exception, SIGINT, SIGTERM, SIGHUP, interpreter exit."""
import atexit
import os
import signal
import subprocess
import time

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGKILL)
HANDLED_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


class Interrupted(SystemExit):
    """A SIGINT, SIGTERM or SIGHUP arrived; exit status 128 + the signal."""

    def __init__(self, signum):
        super().__init__(128 + signum)
        self.signum = signum


class DeadlineMissed(RuntimeError):
    """A wait ran past its deadline; `what` names the event it waited for."""

    def __init__(self, what, waited_s, detail=""):
        super().__init__(f"after {waited_s:.1f} s: not reached: {what}{f' ({detail})' if detail else ''}")
        self.what, self.waited_s = what, waited_s


class ProcessExited(RuntimeError):
    """A watched process ended while a wait still needed it."""

    def __init__(self, process):
        super().__init__(f"{process.name} exited (status {process.returncode}, see {process.log})")
        self.process = process


def group_members(pgid):
    """Pids of the processes in group pgid that still run (zombies left out), from /proc."""
    members = []
    for entry in os.scandir("/proc"):
        if not entry.name.isdigit():
            continue
        try:
            with open(f"/proc/{entry.name}/stat") as f:
                fields = f.read().rsplit(")", 1)[1].split()
        except OSError:
            continue
        # After the command: state, ppid, pgrp.
        if fields[0] != "Z" and int(fields[2]) == pgid:
            members.append(int(entry.name))
    return members


class Process:
    """One started command: its process group is its pid."""

    def __init__(self, name, popen, log):
        self.name, self.popen, self.log = name, popen, log

    @property
    def pid(self):
        return self.popen.pid

    @property
    def returncode(self):
        return self.popen.poll()

    def running(self):
        return self.popen.poll() is None

    def signal_group(self, signum):
        """Sends signum to the process's group; False when it is gone."""
        try:
            os.killpg(self.popen.pid, signum)
            return True
        except (ProcessLookupError, PermissionError):
            return False

    def group_alive(self):
        """True while any process of the group is left (children outlive the leader);
        zombies do not count (an init that does not reap orphans keeps them)."""
        if self.popen.poll() is None:
            return True
        return self.signal_group(0) and bool(group_members(self.popen.pid))

    def wait(self, timeout_s):
        """The exit status, or None when it still runs after timeout_s."""
        try:
            return self.popen.wait(timeout=max(0.0, timeout_s))
        except subprocess.TimeoutExpired:
            return None


class Supervisor:
    """Starts and stops process groups; use as a context manager.

    raise_on_signal: a SIGINT/SIGTERM/SIGHUP raises Interrupted where the
    program is (the `with` then stops everything); else it only sets
    `interrupted` (the signal number), which wait_until() reports by
    returning, for a tool that wants to stop in its own order."""

    def __init__(self, log=None, raise_on_signal=True, grace_s=5.0):
        self.log = log or (lambda message: None)
        self.raise_on_signal = raise_on_signal
        self.grace_s = grace_s
        self.processes = []
        self.interrupted = 0
        self.stopping = False  # set while stopping: a signal then only counts, it interrupts nothing
        self._old_handlers = {}
        self._closed = False

    def __enter__(self):
        atexit.register(self.stop_all)
        for signum in HANDLED_SIGNALS:
            self._old_handlers[signum] = signal.signal(signum, self._on_signal)
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def close(self):
        """Stops everything and gives the signals back to their old handlers."""
        if self._closed:
            return
        self._closed = True
        self.stopping = True
        self.stop_all()
        for signum, handler in self._old_handlers.items():
            signal.signal(signum, handler)
        atexit.unregister(self.stop_all)

    def _on_signal(self, signum, frame):
        self.interrupted = signum
        if self.raise_on_signal and not self.stopping:
            self.log(f"signal {signum}: stopping")
            raise Interrupted(signum)

    def start(self, name, argv, log=None, env=None, cwd=None, pass_fds=()):
        """Starts argv in a new process group (session); output to the file `log`
        (appended), or inherited when log is None. Returns its Process."""
        out = open(log, "ab") if log is not None else None
        try:
            popen = subprocess.Popen(argv, stdout=out, stderr=subprocess.STDOUT if out else None,
                                     stdin=subprocess.DEVNULL, env=env, cwd=cwd, start_new_session=True,
                                     pass_fds=pass_fds)
        finally:
            if out is not None:
                out.close()
        process = Process(name, popen, log)
        self.processes.append(process)
        return process

    def wait_until(self, condition, what, timeout_s=None, watch=(), poll_s=0.2, detail=None):
        """Returns True once condition() holds, False when interrupted (raise_on_signal
        False); raises ProcessExited when a process of `watch` ends first, and
        DeadlineMissed naming `what` (and detail(), if given) after timeout_s."""
        start = time.monotonic()
        while True:
            if condition():
                return True
            if self.interrupted:
                return False
            for process in watch:
                if not process.running():
                    raise ProcessExited(process)
            waited = time.monotonic() - start
            if timeout_s is not None and waited > timeout_s:
                raise DeadlineMissed(what, waited, detail() if detail else "")
            time.sleep(poll_s)

    def pause(self, seconds, poll_s=0.25):
        """Waits seconds (for what cannot be asked, as RViz drawing what it
        received); False when a signal came first (raise_on_signal False)."""
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            if self.interrupted:
                return False
            time.sleep(min(poll_s, max(0.0, deadline - time.monotonic())))
        return not self.interrupted

    def stop(self, process, signals=STOP_SIGNALS, grace_s=None):
        """Each signal in turn to the process's group until the group is gone,
        grace_s [s] after each; True when it is gone."""
        return self.stop_together([process], signals, grace_s)

    def stop_together(self, processes, signals=STOP_SIGNALS, grace_s=None):
        """stop() for several groups at once: each signal to every group left,
        then at most grace_s for all of them. True when all are gone."""
        grace_s = self.grace_s if grace_s is None else grace_s
        for signum in signals:
            left = [p for p in processes if p.group_alive()]
            if not left:
                break
            for p in left:
                p.signal_group(signum)
            deadline = time.monotonic() + grace_s
            while time.monotonic() < deadline and any(p.group_alive() for p in left):
                for p in left:
                    p.popen.poll()  # reaps the leader
                time.sleep(0.05)
        for p in processes:
            if not p.running():
                continue
            p.wait(0.5 if signal.SIGKILL in signals else 0.0)
        return not any(p.group_alive() for p in processes)

    def stop_all(self, one_at_a_time=True):
        """Stops every process started, newest first (one_at_a_time: each group
        gone before the next is signalled, as a ROS master must outlive its nodes)."""
        processes = list(reversed(self.processes))
        if one_at_a_time:
            for p in processes:
                self.stop(p)
        else:
            self.stop_together(processes)
