"""Hosts for tests and benchmarks: Linux network namespaces joined by veth links to a bridge in a
namespace of their own, each process run with a private /dev/shm (a mount namespace), so that
processes in different namespaces talk over UDP only, as on separate machines. Needs root and
iproute2. The namespaces are removed by teardown(), also at exit."""
import atexit
import subprocess


def ip(*args):
    r = subprocess.run(["ip", *args], capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError("ip %s: %s" % (" ".join(args), r.stderr.strip()))


class Hosts:
    """hosts: names; each gets namespace PREFIX+name, address 10.77.0.(i+1)/24 on its eth0."""

    def __init__(self, prefix, hosts):
        self.prefix, self.hosts, self.made = prefix, list(hosts), []
        atexit.register(self.teardown)
        bridge = prefix + "-br"
        self._add(bridge)
        ip("-n", bridge, "link", "add", "br0", "type", "bridge")
        ip("-n", bridge, "link", "set", "br0", "up")
        for i, host in enumerate(self.hosts):
            name, port = self.ns(host), "port%d" % i
            self._add(name)
            ip("link", "add", "eth0", "netns", name, "type", "veth", "peer", "name", port, "netns", bridge)
            ip("-n", bridge, "link", "set", port, "master", "br0", "up")
            ip("-n", name, "addr", "add", "10.77.0.%d/24" % (i + 1), "dev", "eth0")
            ip("-n", name, "link", "set", "lo", "up")
            ip("-n", name, "link", "set", "eth0", "up")
            # DDS discovery is multicast (SPDP, 239.255.0.1): out of the one link.
            ip("-n", name, "route", "add", "224.0.0.0/4", "dev", "eth0")

    def _add(self, name):
        ip("netns", "add", name)
        self.made.append(name)

    def ns(self, host):
        return "%s-%s" % (self.prefix, host)

    def command(self, host, argv):
        """argv run on `host`, with a /dev/shm of its own (the pid is argv's: every step execs)."""
        return ["ip", "netns", "exec", self.ns(host), "unshare", "--mount", "sh", "-c",
                'mount -t tmpfs tmpfs /dev/shm && exec "$0" "$@"', *argv]

    def link(self, host, up):
        ip("-n", self.ns(host), "link", "set", "eth0", "up" if up else "down")

    def teardown(self):
        for name in reversed(self.made):
            subprocess.run(["ip", "netns", "del", name], capture_output=True)
        self.made.clear()
