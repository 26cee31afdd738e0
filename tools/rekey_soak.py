#!/usr/bin/python3
"""Re-keying during a long run (issue #29's bar: "at the configured interval, with 0 commands
lost to it and lateness unchanged"). Two station pairs run side by side on this machine for
the same time, the paper's operator over a 50 ms link each way: one re-keys every
--rekey-after seconds, the other (the control) never within the run. Reports per pair the
re-keys, the commands sent and accepted, every rejection, the largest command age the remote
logged, and both loops' lateness p50/p99 - the control's beside it, measured in the same
minutes. Not part of the test suite (it runs --minutes).

Usage: tools/rekey_soak.py [--minutes 10] [--rekey-after 30] [--out DIR]"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "tests", "integration"))
import scenario  # noqa: E402

BUILD = os.environ.get("TELEMANIP_BUILD", os.path.join(HERE, "..", "build"))
LOCAL = os.path.join(BUILD, "local_station", "local_station")
REMOTE = os.path.join(BUILD, "remote_station", "remote_station")


def start_pair(run_dir, key, seconds, rekey_after_s, rt):
    os.makedirs(run_dir, exist_ok=True)
    rlog = os.path.join(run_dir, "remote.log")
    remote = subprocess.Popen([REMOTE, "--key-file", key, "--bind", "127.0.0.1:0", "--delay", "constant:delay=0.05",
                               "--object", "box40", "--duration", "0", "--log-dir", run_dir, "--rekey-after",
                               str(rekey_after_s), *rt], stdout=open(rlog, "w"), stderr=subprocess.STDOUT)
    sys.path.insert(0, os.path.join(HERE, "..", "tests", "integration"))
    from test_stations import listening_port  # noqa: E402
    port = listening_port(rlog, remote)
    local = subprocess.Popen([LOCAL, "--key-file", key, "--remote", f"127.0.0.1:{port}", "--delay",
                              "constant:delay=0.05", "--operator", "paper", "--duration", str(seconds), "--log-dir",
                              run_dir, "--rekey-after", str(rekey_after_s), *rt],
                             stdout=open(os.path.join(run_dir, "local.log"), "w"), stderr=subprocess.STDOUT)
    return remote, local


def report(run_dir):
    lsum, rsum = scenario.summaries(run_dir)
    lp, rp = lsum["packets"], rsum["packets"]
    rows = scenario.read_csv(os.path.join(run_dir, "remote.csv"))
    local_end = scenario.read_csv(os.path.join(run_dir, "local.csv"))[-1]["t_s"]
    ages = [r["command_age_s"] for r in rows if r["command_age_s"] == r["command_age_s"] and r["t_s"] < local_end]
    first = next(i for i, a in enumerate(ages) if a < 0.2)
    return {"rekeys": lp["handshake"]["rekeys"], "commands_sent": lp["commands_sent"] - lp["handshake_sent"],
            "commands_accepted": rp["command_accepted"], "command_rejected": rp["command_rejected"],
            "feedback_rejected": lp["feedback_rejected"], "stale": rp["command_stale"] + lp["feedback_stale"],
            "largest_command_age_ms": 1000 * max(ages[first:]),
            "local_lateness_us": (lsum["loop"]["lateness_p50_us"], lsum["loop"]["lateness_p99_us"]),
            "remote_lateness_us": (rsum["loop"]["lateness_p50_us"], rsum["loop"]["lateness_p99_us"])}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--minutes", type=float, default=10.0)
    ap.add_argument("--rekey-after", type=float, default=30.0)
    ap.add_argument("--out")
    a = ap.parse_args()
    out = a.out or tempfile.mkdtemp(prefix="telemanip_rekey_soak_")
    os.makedirs(out, exist_ok=True)
    key = os.path.join(out, "k.key")
    if not os.path.exists(key):
        subprocess.run([LOCAL, "--keygen", key], check=True, stdout=subprocess.DEVNULL)
    rt = ["--rt"] if os.geteuid() == 0 else []
    seconds = a.minutes * 60.0
    pairs = {"re-keying": a.rekey_after, "control": 86400.0}
    procs = {name: start_pair(os.path.join(out, name), key, seconds, r, rt) for name, r in pairs.items()}
    for remote, local in procs.values():
        local.wait(timeout=seconds + 120)
    for remote, _ in procs.values():
        remote.send_signal(2)
        remote.wait(timeout=30)
    results = {name: report(os.path.join(out, name)) for name in pairs}
    with open(os.path.join(out, "rekey_soak.json"), "w") as f:
        json.dump({"minutes": a.minutes, "rekey_after_s": a.rekey_after, "results": results}, f, indent=2)
    print(f"{a.minutes:g} min side by side, paper operator, box40, 50 ms each way ({out})")
    print("| pair | re-keys | commands sent | accepted | rejected (cmd / fb) | stale | largest command age | "
          "local lateness p50 / p99 | remote lateness p50 / p99 |")
    print("|---|---|---|---|---|---|---|---|---|")
    for name, r in results.items():
        print(f"| {name} | {r['rekeys']} | {r['commands_sent']} | {r['commands_accepted']} | {r['command_rejected']} / "
              f"{r['feedback_rejected']} | {r['stale']} | {r['largest_command_age_ms']:.1f} ms | "
              f"{r['local_lateness_us'][0]} / {r['local_lateness_us'][1]} us | "
              f"{r['remote_lateness_us'][0]} / {r['remote_lateness_us'][1]} us |")
    lost = [n for n, r in results.items() if r["commands_accepted"] < r["commands_sent"] - 60]
    return 1 if lost or results["re-keying"]["rekeys"] < int(seconds / (a.rekey_after + 1)) else 0


if __name__ == "__main__":
    sys.exit(main())
