#!/usr/bin/python3
"""Two hosts on one machine: remote_station in namespace tm_remote, local_station and
delay_relay in tm_local, joined by a veth pair (netem_scripts/netns). The same assertions as
the localhost end-to-end test. Skipped (with the reason) where it cannot run."""
import os
import subprocess
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(__file__))
import scenario  # noqa: E402
from test_stations import LOCAL, REMOTE, wait_for_line  # noqa: E402
import testmain  # noqa: E402

ROOT = os.path.join(os.path.dirname(__file__), "..", "..")
NETNS = os.path.join(ROOT, "netem_scripts", "netns")
BUILD = os.environ.get("TELEMANIP_BUILD", os.path.join(ROOT, "build"))
RELAY = os.path.join(BUILD, "netem_scripts", "delay_relay")


def why_not():
    if os.geteuid() != 0:
        return "not root: network namespaces need CAP_SYS_ADMIN"
    probe = subprocess.run(["ip", "netns", "add", "tm_probe_it"], capture_output=True, text=True)
    if probe.returncode != 0:
        return f"ip netns does not work here: {probe.stderr.strip()}"
    subprocess.run(["ip", "netns", "del", "tm_probe_it"], capture_output=True)
    return None


class TwoNamespaces(unittest.TestCase):
    def test_stations_across_a_veth_pair_through_the_relay(self):
        reason = why_not()
        if reason:
            self.skipTest(reason)
        tmp = tempfile.TemporaryDirectory(prefix="telemanip_netns_")
        key = os.path.join(tmp.name, "k.key")
        subprocess.run([LOCAL, "--keygen", key], check=True, stdout=subprocess.DEVNULL)
        profile = os.path.join(tmp.name, "profile.csv")
        scenario.write_profile(profile)
        self.assertEqual(subprocess.run([NETNS, "up"]).returncode, 0)
        procs = []
        try:
            ex = lambda side: ["ip", "netns", "exec", f"tm_{side}"]
            rlog = open(os.path.join(tmp.name, "remote.log"), "w")
            remote = subprocess.Popen(ex("remote") + [REMOTE, "--key-file", key, "--bind", "10.77.0.2:47001",
                                                      "--object", "ellipsoid_25x18", "--duration", "0",
                                                      "--log-dir", tmp.name], stdout=rlog, stderr=subprocess.STDOUT)
            procs.append(remote)
            wait_for_line(os.path.join(tmp.name, "remote.log"), "listening on", remote)
            relay = subprocess.Popen(ex("local") + [RELAY, "--listen", "127.0.0.1:47100", "--forward", "10.77.0.2:47001",
                                                    "--delay-fwd", "constant:delay=0.05", "--delay-back",
                                                    "constant:delay=0.05"],
                                     stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
            procs.append(relay)
            with open(os.path.join(tmp.name, "local.log"), "w") as llog:
                subprocess.run(ex("local") + [LOCAL, "--key-file", key, "--remote", "127.0.0.1:47100", "--operator",
                                              profile, "--duration", str(scenario.DURATION_S), "--log-dir", tmp.name],
                               stdout=llog, stderr=subprocess.STDOUT, check=True, timeout=scenario.DURATION_S + 30)
        finally:
            for p in procs:
                p.send_signal(2)
            for p in procs:
                p.wait(timeout=20)
            subprocess.run([NETNS, "down"])
        _, _, lsum, rsum = scenario.check_run(self, tmp.name)
        self.assertEqual(rsum["packets"]["command_rejected"], 0)
        self.assertEqual(lsum["packets"]["feedback_rejected"], 0)
        rtt = lsum["round_trip_T_l_plus_T_r"]["p50_s"]
        self.assertGreater(rtt, 0.095)  # the relay's 2 x 50 ms are there
        self.assertLess(rtt, 0.13)
        listing = subprocess.run(["ip", "netns", "list"], capture_output=True, text=True).stdout
        self.assertNotIn("tm_local", listing)
        tmp.cleanup()


if __name__ == "__main__":
    testmain.main()
