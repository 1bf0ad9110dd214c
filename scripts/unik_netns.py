"""Network-namespace test bed for unik_search field tests (imported by
scripts/field_test and the harness tests).

One hub namespace holds a Linux bridge; every host (robot, logger,
adversary) is a namespace of its own joined to the bridge by a veth pair,
with a multicast route on that veth only. Nothing connects to the machine's
real interfaces. Impairments act on the hub side of each link, per receiving
host: loss and the blackout are nftables bridge rules, duplication an
nftables netdev `dup`, reordering an HTB class with a slow rate that a random
share of packets is steered into. (The kernels this runs on may lack tc
netem, so netem is not used.) Every process started here runs in a process
group of its own (unik_harness.supervise); cleanup() stops them and any
other process left in the namespaces, then deletes the namespaces. It runs
on every exit path: normal return, exception, SIGINT, SIGTERM, SIGHUP.
"""
import atexit
import os
import signal
import subprocess

from unik_harness import supervise

PREFIX = "unik-"


def _run(args, check=True, **kwargs):
    result = subprocess.run(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kwargs)
    if check and result.returncode != 0:
        raise RuntimeError(f"{' '.join(args)} failed: {result.stderr.strip()}")
    return result


def _base36(n):
    digits = "0123456789abcdefghijklmnopqrstuvwxyz"
    out = ""
    while True:
        n, r = divmod(n, 36)
        out = digits[r] + out
        if n == 0:
            return out


def remove_stale():
    """Deletes namespaces left by field tests whose process is gone."""
    listing = _run(["ip", "netns", "list"], check=False).stdout.split()
    for name in listing:
        if not name.startswith(PREFIX):
            continue
        parts = name.split("-")
        if len(parts) >= 3 and parts[1].isdigit() and not os.path.exists(f"/proc/{parts[1]}"):
            for pid in _run(["ip", "netns", "pids", name], check=False).stdout.split():
                try:
                    os.kill(int(pid), signal.SIGKILL)
                except (ProcessLookupError, ValueError):
                    pass
            _run(["ip", "netns", "del", name], check=False)


def check_privileges():
    """Empty when namespaces can be made here, else why not."""
    if os.geteuid() != 0:
        return "network namespaces need root"
    for tool in ("ip", "nft", "tc"):
        if _run(["sh", "-c", f"command -v {tool}"], check=False).returncode != 0:
            return f"{tool} is not installed (scripts/setup installs iproute2 and nftables)"
    return ""


def _chance(p):
    """nft expression true with probability p."""
    return "" if p >= 1.0 else f"numgen random mod 1000 < {int(round(p * 1000))} "


class Network:
    """A bridge and hosts on it; use as a context manager."""

    SUBNET = "10.77.0"

    def __init__(self, log=print):
        self.log = log
        self.tag = _base36(os.getpid())
        self.hub = f"{PREFIX}{os.getpid()}-hub"
        self.hosts = {}  # name -> (namespace, hub-side interface, address)
        self.processes = []  # (supervise.Process, host name)
        self.supervisor = supervise.Supervisor(log=lambda m: log(f"field test: {m}"), raise_on_signal=True)
        self._closed = False

    # -- lifetime --
    def __enter__(self):
        remove_stale()
        atexit.register(self.cleanup)
        # A signal raises supervise.Interrupted (SystemExit 128 + signal): __exit__ cleans up.
        self.supervisor.__enter__()
        _run(["ip", "netns", "add", self.hub])
        self._ns(self.hub, "ip", "link", "set", "lo", "up")
        self._ns(self.hub, "ip", "link", "add", "br0", "type", "bridge", "mcast_snooping", "0")
        self._ns(self.hub, "ip", "link", "set", "br0", "up")
        self._nft("add table bridge unik")
        self._nft("add chain bridge unik forward_filter { type filter hook forward priority 0; policy accept; }")
        self._nft("add chain bridge unik blackout")
        self._nft("add rule bridge unik forward_filter jump blackout")
        self._nft("add table netdev unik")
        return self

    def __exit__(self, *exc):
        self.cleanup()
        return False

    def cleanup(self):
        if self._closed:
            return
        self._closed = True
        self.supervisor.stopping = True  # a second signal must not cut the cleanup short
        self.supervisor.stop_together([p for p, _ in self.processes], signals=(signal.SIGTERM, signal.SIGKILL))
        for ns in [h[0] for h in self.hosts.values()] + [self.hub]:
            self._kill_namespace_processes(ns)
            _run(["ip", "netns", "del", ns], check=False)
        self.supervisor.close()

    @staticmethod
    def _kill_namespace_processes(ns):
        for pid in _run(["ip", "netns", "pids", ns], check=False).stdout.split():
            try:
                os.kill(int(pid), signal.SIGKILL)
            except (ProcessLookupError, ValueError):
                pass

    # -- topology --
    def _ns(self, ns, *args):
        return _run(["ip", "netns", "exec", ns, *args])

    def _nft(self, command):
        return _run(["ip", "netns", "exec", self.hub, "nft", command])

    def add_host(self, name):
        index = len(self.hosts)
        ns = f"{PREFIX}{os.getpid()}-{name}"
        port = f"u{self.tag}p{index}"
        address = f"{self.SUBNET}.{10 + index}"
        _run(["ip", "netns", "add", ns])
        self.hosts[name] = (ns, port, address)
        _run(["ip", "link", "add", port, "netns", self.hub, "type", "veth", "peer", "name", "eth0", "netns", ns])
        self._ns(self.hub, "ip", "link", "set", port, "master", "br0")
        self._ns(self.hub, "ip", "link", "set", port, "up")
        self._ns(ns, "ip", "link", "set", "lo", "up")
        self._ns(ns, "ip", "addr", "add", f"{address}/24", "dev", "eth0")
        self._ns(ns, "ip", "link", "set", "eth0", "up")
        self._ns(ns, "ip", "link", "set", "eth0", "multicast", "on")
        # Multicast goes to the bridge only; the namespace has no other route out.
        self._ns(ns, "ip", "route", "add", "224.0.0.0/4", "dev", "eth0")
        return ns

    def namespace(self, name):
        return self.hosts[name][0]

    def impair(self, name, loss=0.0, duplicate=0.0, reorder=0.0):
        """Impairs delivery to host `name`: each packet lost with probability
        `loss`, duplicated once with `duplicate`, delayed behind later ones
        with `reorder`."""
        _, port, _ = self.hosts[name]
        if loss > 0:
            self._nft(f'add rule bridge unik forward_filter oifname "{port}" '
                      f"{_chance(loss)}counter drop")
        if duplicate > 0 or reorder > 0:
            chain = f"egress_{port}"
            self._nft(f'add chain netdev unik {chain} {{ type filter hook egress device "{port}" priority 0; policy accept; }}')
            if duplicate > 0:
                # The mark keeps the copy from being copied again.
                self._nft(f"add rule netdev unik {chain} meta mark != 1 {_chance(duplicate)}"
                          f'meta mark set 1 counter dup to "{port}"')
            if reorder > 0:
                self._ns(self.hub, "tc", "qdisc", "add", "dev", port, "root", "handle", "1:", "htb", "default", "10",
                         "r2q", "1000")
                self._ns(self.hub, "tc", "class", "add", "dev", port, "parent", "1:", "classid", "1:10", "htb",
                         "rate", "1gbit")
                # ~40 ms per packet of 500 bytes: later packets overtake.
                self._ns(self.hub, "tc", "class", "add", "dev", port, "parent", "1:", "classid", "1:20", "htb",
                         "rate", "100kbit", "ceil", "100kbit", "burst", "1600", "cburst", "1600")
                self._nft(f"add rule netdev unik {chain} {_chance(reorder)}meta priority set 1:20 counter")

    def blackout(self, on):
        """Drops everything between hosts while on (own loopback still works)."""
        if on:
            self._nft("add rule bridge unik blackout counter drop")
        else:
            self._nft("flush chain bridge unik blackout")

    def counters(self):
        return _run(["ip", "netns", "exec", self.hub, "nft", "list", "ruleset"]).stdout

    # -- processes --
    def spawn(self, name, argv, log_path, env=None):
        """Starts argv in host `name`'s namespace, output to log_path; its subprocess.Popen."""
        process = self.start(name, argv, log_path, env)
        return process.popen

    def start(self, name, argv, log_path, env=None):
        """spawn() that returns the supervise.Process."""
        process = self.supervisor.start(f"{name}: {argv[0]}", ["ip", "netns", "exec", self.namespace(name), *argv],
                                        log_path, env)
        self.processes.append((process, name))
        return process

    def kill_host(self, name):
        """Kills every process of host `name` at once (SIGKILL), as a crash."""
        for process, host in self.processes:
            if host == name and process.running():
                process.signal_group(signal.SIGKILL)
        self._kill_namespace_processes(self.namespace(name))
