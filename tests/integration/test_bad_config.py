#!/usr/bin/python3
"""Bad configuration and command lines: one clear line on stderr, exit code 2, no partial run
and nothing written in the log dir."""
import os
import socket
import subprocess
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(__file__))
import testmain  # noqa: E402
from test_stations import LOCAL, REMOTE  # noqa: E402

BUILD = os.environ.get("TELEMANIP_BUILD", os.path.join(os.path.dirname(__file__), "..", "..", "build"))
SIM = os.path.join(BUILD, "sim", "telemanip_sim")
RELAY = os.path.join(BUILD, "netem_scripts", "delay_relay")
LOCAL_HD = os.path.join(BUILD, "tests", "local_station_hd_double")


class BadConfig(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory(prefix="telemanip_badcfg_")
        d = cls.tmp.name
        cls.key = os.path.join(d, "k.key")
        subprocess.run([LOCAL, "--keygen", cls.key], check=True, stdout=subprocess.DEVNULL)

        def write(name, text):
            p = os.path.join(d, name)
            with open(p, "w") as f:
                f.write(text)
            return p

        cls.unknown_key = write("unknown.toml", 'remote = "127.0.0.1:47001"\ninsecure = true\ncolour = "red"\n')
        cls.wrong_type = write("wrong_type.toml", 'remote = "127.0.0.1:47001"\ninsecure = true\nk = "fifteen"\n')
        cls.bad_profile = write("bad_profile.csv", "t_s,gamma_target_rad\n0,0\n1,zero\n")
        cls.bad_object = write("bad_object.toml", 'shape = "box"\nsize_mm = [40, 40]\nmass_kg = 0.1\nfriction = 1\n')
        cls.bad_key = write("bad.key", "not a key\n")
        os.chmod(cls.bad_key, 0o600)
        with open(cls.key) as f:
            cls.open_key = write("open.key", f.read())
        os.chmod(cls.open_key, 0o644)
        cls.busy = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        cls.busy.bind(("127.0.0.1", 0))
        cls.busy_port = cls.busy.getsockname()[1]

    @classmethod
    def tearDownClass(cls):
        cls.busy.close()
        cls.tmp.cleanup()

    def refuse(self, argv, must_mention, log_option="--log-dir"):
        log_dir = tempfile.mkdtemp(dir=self.tmp.name)
        r = subprocess.run(argv + [log_option, log_dir], capture_output=True, text=True, timeout=30)
        self.assertEqual(r.returncode, 2, f"{argv}: rc {r.returncode}\n{r.stdout}{r.stderr}")
        lines = [line for line in r.stderr.splitlines() if line.strip()]
        self.assertEqual(len(lines), 1, f"{argv}: want one line, got {lines}")
        self.assertIn(must_mention, lines[0], argv)
        self.assertEqual(os.listdir(log_dir), [], f"{argv} wrote into the log dir")

    def test_local_station(self):
        ok = [LOCAL, "--remote", "127.0.0.1:47001", "--key-file", self.key]
        cases = [
            ([LOCAL, "--config", self.unknown_key], "colour"),
            ([LOCAL, "--config", self.wrong_type], "--k"),
            (ok + ["--d", "1.0"], "condition (3)"),
            (ok + ["--k", "-3"], "--k"),
            (ok + ["--rate-hz", "abc"], "--rate-hz"),
            (ok + ["--rate-hz", "5"], "--rate-hz"),
            (ok + ["--rate-hz", "20000", "--delay", "constant:delay=20", "--tbar-l", "30", "--d", "100",
                   "--allow-unsafe-gains"], "in flight"),
            (ok + ["--wall-stiffness", "40"], "passive"),
            ([LOCAL, "--remote", "127.0.0.1:47001"], "--key-file"),
            ([LOCAL, "--remote", "127.0.0.1:47001", "--key-file", "/nonexistent.key"], "nonexistent.key"),
            ([LOCAL, "--remote", "127.0.0.1:47001", "--key-file", self.bad_key], "64 hex"),
            ([LOCAL, "--remote", "127.0.0.1:47001", "--key-file", self.open_key], "chmod 600"),
            ([LOCAL, "--remote", "127.0.0.1:47001", "--key-file", self.key, "--insecure"], "not both"),
            ([LOCAL, "--key-file", self.key], "--remote"),
            (ok[:2] + ["nowhere"] + ok[3:], "ADDR:PORT"),
            (ok + ["--operator", self.bad_profile], "line 3"),
            (ok + ["--operator", "/no/such.csv"], "/no/such.csv"),
            (ok + ["--delay", "warp:speed=9"], "warp"),
            (ok + ["--delay", "paper", "--tbar-l", "0.3", "--tbar-r", "0.3"], "--tbar-l"),
            (ok + ["--bind", f"127.0.0.1:{self.busy_port}"], str(self.busy_port)),
            (ok + ["--no-such-option"], "no-such-option"),
            (ok + ["--device", "glove"], "--device"),
            (ok + ["--device", "phantom"], "OpenHaptics"),  # this build has no SDK: how to get it
        ]
        for argv, mention in cases:
            with self.subTest(argv=argv[1:]):
                self.refuse(argv, mention)

    def test_local_station_on_a_phantom(self):
        # local_station built on the HD API double: what a real PHANTOM's start refuses.
        ok = [LOCAL_HD, "--remote", "127.0.0.1:47001", "--key-file", self.key, "--device", "phantom"]
        d = self.tmp.name
        files = {"high": "[base]\ntorque_limit_nm = 5.0\n", "none": "[base]\nlever_m = 0.2\n",
                 "typo": "[base]\ntorque_limit_nm = 0.3\n[safety]\ntorque_rate = 9\n"}
        for name, text in files.items():
            with open(os.path.join(d, f"phantom_{name}.toml"), "w") as f:
                f.write(text)
        good = os.path.join(os.path.dirname(__file__), "..", "devices", "phantom_double.toml")
        cases = [
            (ok, "--phantom-config", ""),
            (ok + ["--phantom-config", "/no/such.toml"], "/no/such.toml", ""),
            (ok + ["--phantom-config", os.path.join(d, "phantom_high.toml")], "continuous torque", ""),
            (ok + ["--phantom-config", os.path.join(d, "phantom_none.toml")], "base.torque_limit_nm is required", ""),
            (ok + ["--phantom-config", os.path.join(d, "phantom_typo.toml")], "safety.torque_rate", ""),
            (ok + ["--phantom-config", good], "reset pose", "calibration=manual"),
        ]
        for argv, mention, double in cases:
            with self.subTest(argv=argv[5:], double=double):
                os.environ["TELEMANIP_HD_DOUBLE"] = double
                try:
                    self.refuse(argv, mention)
                finally:
                    del os.environ["TELEMANIP_HD_DOUBLE"]

    def test_remote_station(self):
        ok = [REMOTE, "--bind", "127.0.0.1:0", "--key-file", self.key]  # port 0: any free one
        unknown = os.path.join(self.tmp.name, "remote_unknown.toml")
        with open(unknown, "w") as f:
            f.write('insecure = true\nobject = "box40"\ncolour = "red"\n')
        cases = [
            ([REMOTE, "--config", unknown], "colour"),
            (ok + ["--object", "unicorn"], "unicorn"),
            (ok + ["--object", self.bad_object], "size_mm"),
            (ok + ["--fd", "0"], "--fd"),
            (ok + ["--estimator", "magic"], "--estimator"),
            (ok + ["--checker-period", "5"], "--checker-period"),
            ([REMOTE, "--bind", "127.0.0.1:0"], "--key-file"),
            (ok + ["--delay", "constant:delay=0.9"], "--tbar-r"),
            (ok + ["--delay", "constant:delay=1e12", "--allow-unsafe-gains"], "86400"),
            ([REMOTE, "--bind", "127.0.0.1:65536", "--key-file", self.key], "port"),
            ([REMOTE, "--bind", f"127.0.0.1:{self.busy_port}", "--key-file", self.key], str(self.busy_port)),
            (ok + ["--delay", "jitter:min=1"], "jitter"),
        ]
        for argv, mention in cases:
            with self.subTest(argv=argv[1:]):
                self.refuse(argv, mention)

    def test_runner_and_relay(self):
        with self.subTest("sim"):
            self.refuse([SIM, "--object", "unicorn"], "unicorn", log_option="--out")
            self.refuse([SIM, "--delay-r2l", "constant:delay=0.9"], "--tbar-r", log_option="--out")
        r = subprocess.run([RELAY, "--listen", "127.0.0.1:1", "--forward", "x:y"], capture_output=True, text=True)
        self.assertEqual(r.returncode, 2)
        self.assertEqual(len(r.stderr.strip().splitlines()), 1)


if __name__ == "__main__":
    testmain.main()
