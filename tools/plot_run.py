#!/usr/bin/python3
"""Figures and merged summary of one run folder (from the stations or from telemanip_sim).

Usage: tools/plot_run.py RUN_DIR|FILE.mcap [--no-figures]

A recording (--record FILE.mcap) is first written back as a run folder beside it, FILE_run/
(telemanip_replay --export: the same CSVs, schemas and summaries the run wrote), and the
figures go there.

Reads local.csv, remote.csv, local_summary.json, remote_summary.json; writes summary.json and,
one per figure of the paper: fig06_orientation.png (gamma^l, gamma^r), fig07_torque_b.png
(tau^l and B), fig08_friction_cone.png (beta1, beta2, alpha), fig09_force.png (f_k, f_d),
fig10_delay.png (T^l + T^r). Prints a short summary.
"""
import json
import math
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import telemetry  # noqa: E402
from telemetry import RAD_TO_DEG  # noqa: E402


def percentile(values, q):
    v = sorted(x for x in values if not math.isnan(x))
    if not v:
        return float("nan")
    return v[min(len(v) - 1, max(0, int(math.ceil(q * len(v))) - 1))]


def summarize(run_dir):
    local_side, remote_side = telemetry.load_run(run_dir)
    loc, rem = local_side.columns(), remote_side.columns()
    lsum, rsum = local_side.summary, remote_side.summary
    holding_level = remote_side.schema.level("grasp_state", "holding")
    holding = [i for i, g in enumerate(rem["grasp_state"]) if g == holding_level]
    valid = [i for i in holding if rem["b"][i] == 0]
    g = rsum.get("grasp", {})
    truth = g.get("truth", {})
    fd, band = remote_side.schema.force_band()
    lp = local_side.schema.parameters
    force = [rem["fk_n"][i] for i in holding]
    err = [(rem["gamma_l_rx_rad"][i] - rem["gamma_r_rad"][i]) * RAD_TO_DEG for i in valid]
    est_err = [(rem["gamma_r_rad"][i] - rem["gamma_true_rad"][i]) * RAD_TO_DEG for i in holding]
    rtt = [x for x in loc["rtt_s"] if x > 0]
    summary = {
        "run_dir": os.path.abspath(run_dir),
        "duration_s": rem["t_s"][-1] - rem["t_s"][0] if rem["t_s"] else 0,
        "grasp": {
            "acquired_after_s": rsum.get("grasp", {}).get("acquired_after_s"),
            "object_dropped": bool(max(rem["object_dropped"], default=0)),
            "holding_iterations": len(holding),
        },
        "tracking": {
            "rms_gamma_l_minus_gamma_r_deg_while_b0": math.sqrt(sum(e * e for e in err) / len(err)) if err else None,
            "median_abs_error_deg_while_b0": percentile([abs(e) for e in err], 0.5) if err else None,
            "eq15_minus_true_rms_deg": math.sqrt(sum(e * e for e in est_err) / len(est_err)) if est_err else None,
            "true_angle_range_deg": [min(rem["gamma_true_rad"][i] for i in holding) * RAD_TO_DEG,
                                     max(rem["gamma_true_rad"][i] for i in holding) * RAD_TO_DEG] if holding else None,
        },
        # Band, episodes and truth are the remote station's own figures (remote_summary.json).
        "wall": {"time_with_b_s": g.get("time_with_b_s"), "b_episodes": g.get("b_episodes")},
        "force": {
            "f_d_n": fd,
            "band_n": band,
            "min_n": min(force) if force else None,
            "max_n": max(force) if force else None,
            "within_fd_1p5_fraction": g.get("force_within_fd_1p5_fraction"),
        },
        "truth": truth,
        "delay": {
            "bound_tbar_l_plus_tbar_r_s": lp["tbar_l_s"] + lp["tbar_r_s"],
            "round_trip_T_l_plus_T_r_p50_s": percentile(rtt, 0.5),
            "round_trip_p99_s": percentile(rtt, 0.99),
            "round_trip_max_s": max(rtt) if rtt else None,
            "round_trip_min_s": min(rtt) if rtt else None,
            "one_way_T_l_p50_s_same_host": percentile(rem["command_age_s"], 0.5),
        },
        # What the operator felt: how far gamma^l got against the target, the torque with and
        # without B (the local station's own means, local_summary.json).
        "operator": {
            "gamma_l_range_deg": [min(loc["gamma_l_rad"]) * RAD_TO_DEG, max(loc["gamma_l_rad"]) * RAD_TO_DEG] if loc["gamma_l_rad"] else None,
            "gamma_target_range_deg": [min(loc["gamma_target_rad"]) * RAD_TO_DEG, max(loc["gamma_target_rad"]) * RAD_TO_DEG]
            if loc["gamma_target_rad"] else None,
            "tau_l_abs_mean_b1_nm": lsum.get("tau_l_abs_mean_b1"),
            "tau_l_abs_mean_b0_nm": lsum.get("tau_l_abs_mean_b0"),
        },
        # The C++ figures of #16 (local_summary.json): the stability verdict, what the operator
        # feels, the energy at the device port.
        "stability": lsum.get("stability"),
        "metrics": lsum.get("metrics"),
        "packets": {"local": lsum.get("packets", {}), "remote": rsum.get("packets", {})},
        "loop_lateness": {"local": lsum.get("loop", {}), "remote": rsum.get("loop", {})},
        "virtual_time": rsum.get("virtual_time"),
    }
    with open(os.path.join(run_dir, "summary.json"), "w") as f:
        json.dump(summary, f, indent=2)
    return loc, rem, summary, holding


def figures(run_dir, loc, rem, s, hold):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fd, band = s["force"]["f_d_n"], s["force"]["band_n"]
    bound_s = s["delay"]["bound_tbar_l_plus_tbar_r_s"]
    t0 = min(loc["t_s"][0], rem["t_s"][0])
    tl = [t - t0 for t in loc["t_s"]]
    tr = [t - t0 for t in rem["t_s"]]

    def save(fig, name):
        fig.tight_layout()
        fig.savefig(os.path.join(run_dir, name), dpi=110)
        plt.close(fig)

    fig, ax = plt.subplots(figsize=(9, 3.6))
    ax.plot(tl, [g * RAD_TO_DEG for g in loc["gamma_l_rad"]], label=r"$\gamma^l$ (local)")
    ax.plot(tr, [g * RAD_TO_DEG for g in rem["gamma_r_rad"]], label=r"$\gamma^r$ (remote estimate, eq. 15)")
    ax.plot(tr, [g * RAD_TO_DEG for g in rem["gamma_true_rad"]], "--", lw=1, label="true object angle (simulator only)")
    ax.set_xlabel("t [s]"); ax.set_ylabel("orientation [deg]"); ax.grid(alpha=.3); ax.legend(loc="best", fontsize=8)
    ax.set_title("Fig. 6: local orientation and remote object orientation")
    save(fig, "fig06_orientation.png")

    fig, ax = plt.subplots(figsize=(9, 3.6))
    ax.plot(tl, loc["tau_l"], label=r"$\tau^l$ (eq. 1)")
    ax.plot(tl, loc["tau_device_nm"], lw=1, label="device torque [Nm]")
    if "tau_wall" in loc:
        ax.plot(tl, loc["tau_wall"], lw=1, label="wall spring part of $\\tau^l$")
    ax.set_xlabel("t [s]"); ax.set_ylabel("torque"); ax.grid(alpha=.3)
    ax2 = ax.twinx()
    ax2.fill_between(tl, loc["b_rx"], step="post", color="tab:red", alpha=.15, label="B received")
    ax2.set_ylim(-0.05, 1.5); ax2.set_ylabel("B")
    h1, l1 = ax.get_legend_handles_labels(); h2, l2 = ax2.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, loc="best", fontsize=8)
    ax.set_title("Fig. 7: local torque and B (1 = movement not valid)")
    save(fig, "fig07_torque_b.png")

    fig, ax = plt.subplots(figsize=(9, 3.6))
    ax.plot([tr[i] for i in hold], [rem["beta1_rad"][i] for i in hold], label=r"$\beta_1$")
    ax.plot([tr[i] for i in hold], [rem["beta2_rad"][i] for i in hold], label=r"$\beta_2$")
    ax.plot([tr[i] for i in hold], [rem["alpha_rad"][i] for i in hold], "k--", label=r"$\alpha = \arctan\mu$")
    ax.set_xlabel("t [s]"); ax.set_ylabel("angle [rad]"); ax.grid(alpha=.3); ax.legend(loc="best", fontsize=8)
    ax.set_title("Fig. 8: angles between grasp line and pad normals, and the friction cone")
    save(fig, "fig08_friction_cone.png")

    fig, ax = plt.subplots(figsize=(9, 3.6))
    ax.plot(tr, rem["fk_n"], label=r"$f_k$ (pads' reading)")
    if "f1_true_n" in rem:
        grip = [0.5 * (a + b) for a, b in zip(rem["f1_true_n"], rem["f2_true_n"])]
        ax.plot(tr, grip, "--", lw=1, label="true grip (simulator only)")
    ax.axhline(fd, color="k", ls="--", label=r"$f_d$")
    ax.axhspan(fd - band, fd + band, color="tab:green", alpha=.08, label=rf"$f_d \pm {band:g}$ N")
    ax.set_xlabel("t [s]"); ax.set_ylabel("force [N]"); ax.grid(alpha=.3); ax.legend(loc="best", fontsize=8)
    ax.set_title("Fig. 9: grasping force and desired force")
    save(fig, "fig09_force.png")

    fig, ax = plt.subplots(figsize=(9, 3.6))
    pts = [(t, r) for t, r in zip(tl, loc["rtt_s"]) if r > 0]
    ax.plot([p[0] for p in pts], [p[1] for p in pts], label=r"$T^l + T^r$ (round trip, echo fields)")
    ax.axhline(bound_s, color="k", ls="--", label=rf"bound $^*T^l + ^*T^r$ = {bound_s:g} s")
    ax.set_xlabel("t [s]"); ax.set_ylabel("delay [s]"); ax.grid(alpha=.3); ax.legend(loc="best", fontsize=8)
    ax.set_ylim(bottom=0)
    ax.set_title("Fig. 10: time delay in the communication channel")
    save(fig, "fig10_delay.png")


def summary_lines(s):
    """The run's figures as text lines (the README's demo block is exactly these)."""
    t, f, d, w = s["tracking"], s["force"], s["delay"], s["wall"]
    band = f"f_d +- {f['band_n']:g} N"
    fmt = lambda v, spec: ("n/a" if v is None or (isinstance(v, float) and math.isnan(v)) else format(v, spec))  # noqa: E731
    out = [f"grasp acquired after {fmt(s['grasp']['acquired_after_s'], '.2f')} s, object dropped: {s['grasp']['object_dropped']}",
           f"tracking (B = 0): RMS {fmt(t['rms_gamma_l_minus_gamma_r_deg_while_b0'], '.2f')} deg, "
           f"median |err| {fmt(t['median_abs_error_deg_while_b0'], '.2f')} deg; eq.15 vs true RMS {fmt(t['eq15_minus_true_rms_deg'], '.2f')} deg",
           f"wall: B = 1 for {fmt(w['time_with_b_s'], '.1f')} s in {w['b_episodes']} episodes",
           f"force: {fmt(f['min_n'], '.2f')}..{fmt(f['max_n'], '.2f')} N, "
           f"{fmt(100 * f['within_fd_1p5_fraction'] if f['within_fd_1p5_fraction'] is not None else None, '.1f')}% within {band}"]
    tr = s.get("truth") or {}
    if tr.get("grip_within_fd_1p5_fraction") is not None:
        out.append(f"true grip (simulator): {fmt(tr['grip_min_n'], '.2f')}..{fmt(tr['grip_max_n'], '.2f')} N, "
                   f"{fmt(100 * tr['grip_within_fd_1p5_fraction'], '.1f')}% within {band}; pad reading - truth RMS "
                   f"{fmt(tr['pad_force_error_rms_n'], '.3f')} N; contact point error p90 {fmt(tr['contact_point_error_p90_mm'], '.2f')} mm")
    op = s.get("operator")
    if op and op.get("gamma_l_range_deg"):
        b1, b0 = op.get("tau_l_abs_mean_b1_nm"), op.get("tau_l_abs_mean_b0_nm")
        ratio = f" ({b1 / b0:.1f}x)" if b1 is not None and b0 else ""
        out.append(f"operator: gamma^l {op['gamma_l_range_deg'][0]:+.1f}..{op['gamma_l_range_deg'][1]:+.1f} deg against targets "
                   f"{op['gamma_target_range_deg'][0]:+.1f}..{op['gamma_target_range_deg'][1]:+.1f} deg; mean |tau^l| "
                   f"{fmt(b1, '.2f')} Nm with B = 1, {fmt(b0, '.2f')} Nm with B = 0{ratio}")
    st, m = s.get("stability"), s.get("metrics")
    if st and m:
        w, e = m["wall"], m["energy"]
        past = w["max_penetration_rad"] * RAD_TO_DEG
        out.append(f"stability: {st['verdict']}; free-motion |tau| RMS {fmt(m['free_motion_tau_rms_nm'], '.2f')} Nm; "
                   f"wall felt {fmt(w['stiffness_felt_nm_per_rad'], '.2f')} Nm/rad, at most {past:.1f} deg past it, "
                   f"B {fmt(w['b_feedback_age_mean_s'], '.3f')} s old on arrival; operator work min "
                   f"{round(e['operator_work_min_j'], 3) + 0.0:.3f} J, final {e['operator_work_final_j']:.2f} J")
    if tr.get("tracking_vs_true_rms_rad") is not None:
        out.append(f"gamma^l vs the true object angle (B = 0): RMS {tr['tracking_vs_true_rms_rad'] * RAD_TO_DEG:.2f} deg, "
                   f"final {tr['tracking_vs_true_final_rad'] * RAD_TO_DEG:+.2f} deg")
    out.append(f"delay T^l+T^r: p50 {fmt(d['round_trip_T_l_plus_T_r_p50_s'], '.3f')} s, p99 {fmt(d['round_trip_p99_s'], '.3f')} s, "
               f"min {fmt(d.get('round_trip_min_s'), '.3f')} s, max {fmt(d['round_trip_max_s'], '.3f')} s")
    lp, rp = s["packets"]["local"], s["packets"]["remote"]
    out.append(f"packets: commands sent {lp.get('commands_sent')} / accepted {rp.get('command_accepted')} / rejected {rp.get('command_rejected')}; "
               f"feedback sent {rp.get('feedback_sent')} / accepted {lp.get('feedback_accepted')} / rejected {lp.get('feedback_rejected')}")
    ll, rl = s["loop_lateness"]["local"], s["loop_lateness"]["remote"]
    us = lambda v: fmt(v, ".0f")  # noqa: E731
    out.append(f"loop lateness p50/p99/max: local {us(ll.get('lateness_p50_us'))}/{us(ll.get('lateness_p99_us'))}/{us(ll.get('lateness_max_us'))} us, "
               f"remote {us(rl.get('lateness_p50_us'))}/{us(rl.get('lateness_p99_us'))}/{us(rl.get('lateness_max_us'))} us")
    return out


def print_summary(s):
    print(f"run: {s['run_dir']}")
    for line in summary_lines(s):
        print("  " + line)


def replay_program():
    """telemanip_replay from the build tree (TELEMANIP_BUILD, else ./build), else the installed one."""
    here = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
    build = os.environ.get("TELEMANIP_BUILD", os.path.join(here, "build"))
    built = os.path.join(build, "remote_station", "telemanip_replay")
    return built if os.path.exists(built) else "telemanip_replay"


def run_folder_of(path):
    """A run folder as given, or the one a recording is exported into (FILE.mcap -> FILE_run/)."""
    if not path.endswith(".mcap"):
        return path
    out = path[: -len(".mcap")] + "_run"
    if not os.path.isdir(out):
        subprocess.run([replay_program(), path, "--export", out, "--show", "0"], check=True, stdout=subprocess.DEVNULL)
    return out


def main():
    if len(sys.argv) < 2:
        print(__doc__)
        return 2
    run_dir = run_folder_of(sys.argv[1])
    loc, rem, s, hold = summarize(run_dir)
    if "--no-figures" not in sys.argv:
        figures(run_dir, loc, rem, s, hold)
    print_summary(s)
    return 0


if __name__ == "__main__":
    sys.exit(main())
