#!/usr/bin/python3
"""The netem scripts: dry-run output against the expected tc/ip commands, and the plain
refusal (non-zero, naming the relay) where the kernel has no netem."""
import os
import sys
import subprocess
import unittest
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import testmain  # noqa: E402

ROOT = os.path.join(os.path.dirname(__file__), "..", "..")
SCRIPTS = os.path.join(ROOT, "netem_scripts")
BUILD = os.environ.get("TELEMANIP_BUILD", os.path.join(ROOT, "build"))


def run(*args, env=None):
    e = dict(os.environ)
    e.update(env or {})
    return subprocess.run([os.path.join(SCRIPTS, args[0]), *args[1:]], capture_output=True, text=True, env=e,
                          timeout=60)


def netem_available():
    probe = subprocess.run(["bash", "-c", f". {SCRIPTS}/lib.sh; netem_available"], capture_output=True)
    return probe.returncode == 0


class DryRun(unittest.TestCase):
    def test_loopback_up_profiles(self):
        base = [
            "tc qdisc del dev lo root",
            "tc qdisc add dev lo root handle 1: prio bands 4 priomap 3 3 3 3 3 3 3 3 3 3 3 3 3 3 3 3",
            None,
            "tc filter add dev lo protocol ip parent 1:0 prio 1 u32 match ip protocol 17 0xff match ip dport 47005 0xffff flowid 1:1",
            "tc filter add dev lo protocol ip parent 1:0 prio 1 u32 match ip protocol 17 0xff match ip sport 47005 0xffff flowid 1:1",
        ]
        for profile, netem in [("constant", "delay 300ms"), ("paper", "delay 425ms"), ("loss", "delay 50ms loss 5%"),
                               ("dup", "delay 50ms duplicate 10%")]:
            r = run("loopback", "--dry-run", "--port", "47005", "up", profile)
            self.assertEqual(r.returncode, 0, r.stderr)
            expected = list(base)
            expected[2] = f"tc qdisc add dev lo parent 1:1 handle 10: netem {netem}"
            self.assertEqual(r.stdout.splitlines(), expected, profile)
        self.assertNotEqual(run("loopback", "--dry-run", "up", "warp").returncode, 0)

    def test_loopback_down_and_status(self):
        self.assertEqual(run("loopback", "--dry-run", "down").stdout.splitlines(), ["tc qdisc del dev lo root"])
        self.assertEqual(run("loopback", "--dry-run", "status").stdout.splitlines(),
                         ["tc qdisc show dev lo", "tc filter show dev lo"])

    def test_vary_follows_the_shim_model(self):
        relay = os.path.join(BUILD, "netem_scripts", "delay_relay")
        r = run("vary", "--dry-run", "--spec", "constant:delay=0.25", "--step", "0.5", "--duration", "1",
                env={"DELAY_RELAY": relay})
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(r.stdout.splitlines(), ["tc qdisc change dev lo parent 1:1 handle 10: netem delay 250.000ms"] * 3)
        r = run("vary", "--dry-run", "--spec", "bounded:min=0.2,max=0.65,slew=0.5", "--step", "0.1", "--duration", "30",
                env={"DELAY_RELAY": relay})
        delays = [float(line.split()[-1][:-2]) for line in r.stdout.splitlines()]
        self.assertEqual(len(delays), 301)
        self.assertTrue(all(200.0 <= d <= 650.0 for d in delays))
        self.assertTrue(all(abs(b - a) <= 0.5 * 100.0 + 1e-6 for a, b in zip(delays, delays[1:])))  # slew bound

    def test_netns_commands(self):
        r = run("netns", "--dry-run", "up", "--netem", "delay 100ms")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(r.stdout.splitlines(), [
            "ip netns del tm_local", "ip netns del tm_remote", "ip link del tm-l",
            "ip netns add tm_local", "ip netns add tm_remote",
            "ip link add tm-l type veth peer name tm-r",
            "ip link set tm-l netns tm_local", "ip link set tm-r netns tm_remote",
            "ip -n tm_local addr add 10.77.0.1/30 dev tm-l", "ip -n tm_remote addr add 10.77.0.2/30 dev tm-r",
            "ip -n tm_local link set lo up", "ip -n tm_remote link set lo up",
            "ip -n tm_local link set tm-l up", "ip -n tm_remote link set tm-r up",
            "ip netns exec tm_local tc qdisc add dev tm-l root netem delay 100ms",
            "ip netns exec tm_remote tc qdisc add dev tm-r root netem delay 100ms",
        ])
        self.assertEqual(run("netns", "--dry-run", "down").stdout.splitlines(),
                         ["ip netns del tm_local", "ip netns del tm_remote", "ip link del tm-l"])
        self.assertEqual(run("netns", "--dry-run", "exec", "remote", "true").stdout.splitlines(),
                         ["ip netns exec tm_remote true"])

    def test_help(self):
        for s in ("loopback", "vary", "netns"):
            r = run(s, "--help")
            self.assertEqual(r.returncode, 0)
            self.assertIn("Usage", r.stdout)


class WithoutNetem(unittest.TestCase):
    def test_missing_netem_is_a_clear_refusal(self):
        if os.geteuid() != 0:
            self.skipTest("needs root to probe the kernel for netem")
        if netem_available():
            self.skipTest("this kernel has netem")
        for args in (["loopback", "up", "constant"], ["netns", "up", "--netem", "delay 10ms"]):
            r = run(*args)
            self.assertNotEqual(r.returncode, 0, args)
            self.assertIn("no netem", r.stderr)
            self.assertIn("delay_relay", r.stderr)
        # netns up without netem still works, and down leaves nothing behind.
        self.assertEqual(run("netns", "up").returncode, 0)
        self.assertEqual(run("netns", "down").returncode, 0)
        listing = subprocess.run(["ip", "netns", "list"], capture_output=True, text=True).stdout
        self.assertNotIn("tm_local", listing)


if __name__ == "__main__":
    testmain.main()
