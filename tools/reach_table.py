#!/usr/bin/python3
"""Reachable range of every shipped object: where B first rises when the operator pushes to +40
and to -40 deg (no delay), the eq. 15 error against the true angle, and the runner speed.
Prints a Markdown table. Usage: tools/reach_table.py (from the repository root, after building)."""
import csv, os, subprocess, math
D = 180 / math.pi
objs = sorted(f[:-5] for f in os.listdir("remote_station/objects") if f.endswith(".toml"))
prof = "/tmp/reach_profile.csv"
with open(prof, "w") as f:
    f.write("t_s,gamma_target_rad\n0,0\n4,0\n16,%f\n24,%f\n26,0\n30,0\n42,%f\n50,%f\n52,0\n56,0\n" % (40/D, 40/D, -40/D, -40/D))
print("| object | B first rises going + (estimate / true) | going - (estimate / true) | eq. 15 - true, RMS | x real time |")
print("|---|---|---|---|---|")
for o in objs:
    out = f"/tmp/reach/{o}"
    subprocess.run(["build/sim/telemanip_sim", "--quiet", "--object", o, "--operator", prof, "--delay-l2r", "none", "--delay-r2l", "none", "--duration", "56", "--out", out], check=True, stdout=subprocess.DEVNULL)
    rows = list(csv.DictReader(open(f"{out}/remote.csv")))
    t0 = float(rows[0]["t_s"])
    def first_b(t_from, t_to):
        for r in rows:
            t = float(r["t_s"]) - t0
            if t_from <= t <= t_to and r["b"] == "1":
                return float(r["gamma_r_rad"]) * D, float(r["gamma_true_rad"]) * D
        return None
    up, down = first_b(4, 26), first_b(30, 52)
    hold = [r for r in rows if r["grasp_state"] == "3"]
    rms = math.sqrt(sum((float(r["gamma_r_rad"]) - float(r["gamma_true_rad"])) ** 2 for r in hold) / len(hold)) * D
    import json
    x = json.load(open(f"{out}/remote_summary.json"))["virtual_time"]["x_real_time"]
    fmt = lambda v: f"{v[0]:+.1f} / {v[1]:+.1f} deg" if v else "not reached by ±40 deg"
    print(f"| `{o}` | {fmt(up)} | {fmt(down)} | {rms:.1f} deg | {x:.0f}x |")
