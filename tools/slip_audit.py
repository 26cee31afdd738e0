#!/usr/bin/python3
"""Slip, judged by the simulator's truth: the figures of issue #24 from one telemanip_sim run
folder (remote.csv, its schema and remote_summary.json).

- opposite_s: time holding with B = 0 while the object is more than 1 deg on the other side of
  zero from the command (the command itself more than 1 deg from zero)
- windows / same_direction: 1 s windows in which the true angle moves more than 0.5 deg, and
  the fraction of them in which gamma^r (what the operator sees) moves the same way
- jam_s: time with B = 1 for more than 1 s after the command has come back to the near side of
  where gamma^r stands (the way back, opposite to the push that raised B) by more than 0.1 deg
- gone_s: time with grasp_state holding while a pad's true normal force is below 0.2 N or the
  object has fallen
- final_error_deg: the last command minus the true angle
- from the summary's grasp.slip block: alarms, true events, detected within 100 ms, events per
  push direction, the largest true angle lost in one event, the friction learned

Used by tools/slip_grid.py and tests/integration/test_contact_truth.py; run alone it prints
the figures of the folders given: tools/slip_audit.py RUN_DIR [...]"""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import telemetry  # noqa: E402
from telemetry import RAD_TO_DEG  # noqa: E402

WINDOW_S = 1.0
GONE_FORCE_N = 0.2


def slip_figures(run_dir):
    _, remote = telemetry.load_run(run_dir)
    schema = remote.schema
    holding = schema.level("grasp_state", "holding")
    lost = schema.level("grasp_state", "LOST")
    period = schema.data["parameters"]["checker_period_s"]
    rows = remote.rows
    held = [r for r in rows if r["grasp_state"] in (holding, lost)]
    deg = lambda r, k: r[k] * RAD_TO_DEG
    opposite = sum(period for r in held if r["grasp_state"] == holding and r["b"] == 0
                   and abs(deg(r, "gamma_l_rx_rad")) > 1.0
                   and deg(r, "gamma_true_rad") * math.copysign(1.0, r["gamma_l_rx_rad"]) < -1.0)
    step = max(1, round(WINDOW_S / period))
    windows = same = 0
    for i in range(0, len(held) - step, step):
        a, b = held[i], held[i + step]
        d_true = deg(b, "gamma_true_rad") - deg(a, "gamma_true_rad")
        if abs(d_true) > 0.5:
            windows += 1
            same += (deg(b, "gamma_r_rad") - deg(a, "gamma_r_rad")) * d_true > 0
    jam = run_b = push = 0.0
    for r in held:
        err = deg(r, "gamma_l_rx_rad") - deg(r, "gamma_r_rad")
        if r["b"] == 0:
            run_b = push = 0.0
            continue
        if push == 0.0:
            push = math.copysign(1.0, err)
        if err * push < 0 and abs(err) > 0.1:
            run_b += period
            if run_b > 1.0:
                jam += period
        else:
            run_b = 0.0
    gone = sum(period for r in rows if r["grasp_state"] == holding
               and (min(r["f1_true_n"], r["f2_true_n"]) < GONE_FORCE_N or r["object_dropped"] == 1))
    last = held[-1] if held else rows[-1]
    s = remote.summary["grasp"]
    sl = s["slip"]
    return {
        "opposite_s": opposite,
        "windows": windows,
        "same_windows": same,
        "same_direction": same / windows if windows else 1.0,
        "jam_s": jam,
        "gone_s": gone,
        "dropped": bool(s["object_dropped"]),
        "final_error_deg": deg(last, "gamma_l_rx_rad") - deg(last, "gamma_true_rad"),
        "alarms": sl["alarms"],
        "true_events": sl["true_events"],
        "true_events_detected": sl["true_events_detected"],
        "events_per_push": max(sl["true_events_positive_push"], sl["true_events_negative_push"]),
        "angle_lost_max_deg": sl["true_angle_lost_max_rad"] * RAD_TO_DEG,
        "true_slipping_s": sl["true_slipping_time_s"],
        "mu_hat": sl["mu_hat_final"],
        "grip_in_band": s["truth"]["grip_within_fd_1p5_fraction"],
    }


if __name__ == "__main__":
    for d in sys.argv[1:]:
        f = slip_figures(d)
        print(os.path.basename(d.rstrip("/")), " ".join(f"{k}={v:.3g}" if isinstance(v, float) else f"{k}={v}"
                                                        for k, v in f.items()))
