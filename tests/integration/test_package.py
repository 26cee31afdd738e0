#!/usr/bin/python3
"""The install a user puts on a robot's computer: `cmake --install` into a prefix and the .deb
from `cpack -G DEB`, unpacked with `dpkg-deb -x` into a scratch folder. The programs run from
there, find their objects beside themselves (an object that exists only in the unpacked tree
loads from any working directory), and the package's dependencies are Debian runtime packages
computed from the binaries."""
import glob
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(__file__))
import testmain  # noqa: E402

BUILD = os.environ.get("TELEMANIP_BUILD", os.path.join(os.path.dirname(__file__), "..", "..", "build"))


class Package(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory(prefix="telemanip_pkg_")

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def run_installed(self, root, extra_env=None):
        """remote_station from root, from another working directory, with an object that only
        the installed tree has."""
        objects = os.path.join(root, "share", "telemanip", "objects")
        self.assertTrue(os.path.isfile(os.path.join(objects, "box40.toml")))
        shutil.copy(os.path.join(objects, "box40.toml"), os.path.join(objects, "only_in_this_tree.toml"))
        log_dir = os.path.join(self.tmp.name, "log_" + os.path.basename(root.rstrip("/")))
        env = {k: v for k, v in os.environ.items() if k != "TELEMANIP_OBJECTS_DIR"}
        for program in ("remote_station", "local_station", "telemanip_sim", "telemanip_replay", "delay_relay"):
            r = subprocess.run([os.path.join(root, "bin", program), "--help"], capture_output=True, text=True, env=env)
            self.assertEqual(r.returncode, 0, program + r.stderr)
        r = subprocess.run([os.path.join(root, "bin", "remote_station"), "--insecure", "--bind", "127.0.0.1:0",
                            "--object", "only_in_this_tree", "--duration", "0.5", "--log-dir", log_dir],
                           capture_output=True, text=True, cwd="/", env=env, timeout=60)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertTrue(os.path.isfile(os.path.join(log_dir, "remote_summary.json")))

    def test_cmake_install_into_a_prefix(self):
        prefix = os.path.join(self.tmp.name, "prefix")
        subprocess.run(["cmake", "--install", BUILD, "--prefix", prefix], check=True, stdout=subprocess.DEVNULL)
        for f in ("share/telemanip/tools/plot_run.py", "share/telemanip/netem_scripts/loopback",
                  "share/telemanip/netem_scripts/lib.sh", "share/telemanip/clients/python/telemanip_client/wire.py",
                  "share/telemanip/clients/python/examples/sine_operator.py", "share/doc/telemanip/PROTOCOL.md",
                  "share/telemanip/layouts/telemanip.foxglove-layout.json"):
            self.assertTrue(os.path.exists(os.path.join(prefix, f)), f)
        self.run_installed(prefix)

    def test_the_deb_unpacks_and_runs_with_debian_dependencies(self):
        if shutil.which("cpack") is None or shutil.which("dpkg-deb") is None or shutil.which("dpkg-shlibdeps") is None:
            self.skipTest("cpack, dpkg-deb or dpkg-shlibdeps (dpkg-dev) is missing")
        out = os.path.join(self.tmp.name, "deb")
        subprocess.run(["cpack", "-G", "DEB", "-B", out], cwd=BUILD, check=True, stdout=subprocess.DEVNULL)
        debs = glob.glob(os.path.join(out, "telemanip_*.deb"))
        self.assertEqual(len(debs), 1, debs)
        depends = subprocess.run(["dpkg-deb", "-f", debs[0], "Depends"], capture_output=True, text=True,
                                 check=True).stdout
        for lib in ("libsodium", "libmujoco", "libspdlog", "libfmt"):
            self.assertIn(lib, depends)
        root = os.path.join(self.tmp.name, "unpacked")
        subprocess.run(["dpkg-deb", "-x", debs[0], root], check=True)
        self.run_installed(os.path.join(root, "usr"))
        print(f"\n{os.path.basename(debs[0])}: {os.path.getsize(debs[0]) // 1024} kB; Depends: {depends.strip()}")


if __name__ == "__main__":
    testmain.main()
