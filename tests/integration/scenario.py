"""Shared scenario and assertions for the integration tests (real binaries and the runner)."""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools"))
import telemetry  # noqa: E402  (the CSVs read with their schema: units, levels, f_d, the band)
from telemetry import DEG_TO_RAD, RAD_TO_DEG  # noqa: E402,F401

# Operator target: rest while the grasp is acquired, a reachable hold at +6 deg, a push to
# +40 deg (beyond the reach of every object used here), back to 0.
PROFILE = [(0, 0), (3, 0), (5, 6), (10, 6), (12, 40), (17, 40), (19, 0), (22, 0)]
DURATION_S = 22.0


def write_profile(path):
    with open(path, "w") as f:
        f.write("t_s,gamma_target_rad\n")
        for t, g in PROFILE:
            f.write(f"{t},{g * DEG_TO_RAD}\n")


def read_csv(path):
    """Rows as floats, the header checked against the schema beside the CSV. A station killed
    with -9 may leave one partial last line: it is dropped."""
    return telemetry.read_rows(path, telemetry.read_schema(path))


def schema(csv_path):
    return telemetry.read_schema(csv_path)


def holding(csv_path):
    """The number grasp_state stores for 'holding' (from the CSV's schema)."""
    return telemetry.read_schema(csv_path).level("grasp_state", "holding")


def load(run_dir):
    local, remote = telemetry.load_run(run_dir)
    return local.rows, remote.rows, local.summary, remote.summary


def summaries(run_dir):
    """(local, remote) summaries of a run folder, its CSVs not read (a 60 s run's local.csv
    takes ~0.1 s of Python to parse)."""
    return tuple(telemetry.load_json(telemetry.summary_path(os.path.join(run_dir, f"{side}.csv")))
                 for side in ("local", "remote"))


def check_run(test, run_dir):
    """The end-to-end assertions of the issue, on a run folder."""
    local_side, remote_side = telemetry.load_run(run_dir)
    local, remote, rsum = local_side.rows, remote_side.rows, remote_side.summary
    lsum = local_side.summary
    # The windows come from what the simulated operator did (local.csv's gamma_target_rad), not
    # from the wall clock: a loaded machine skips late ticks, and the profile's time then lags.
    push_rows = [r["t_s"] for r in local if r["gamma_target_rad"] > 39.999 * DEG_TO_RAD]
    push = (min(push_rows), max(push_rows))
    # The hold at 6 deg ends where the push begins (the ramp back from 40 deg passes 6 deg too,
    # and a row can land on it exactly).
    t_hold_end = max(r["t_s"] for r in local if abs(r["gamma_target_rad"] - 6 * DEG_TO_RAD) < 1e-6 and r["t_s"] < push[0])
    # gamma^r follows gamma^l to within 1 deg at the end of a reachable hold (local side view).
    end_hold = [r for r in local if t_hold_end - 0.5 <= r["t_s"] <= t_hold_end]
    test.assertTrue(end_hold, "no local rows at the end of the reachable hold")
    # Median over the last 0.5 s: eq. 15 closes the loop with a small limit cycle.
    errs = sorted(abs(r["gamma_l_rad"] - r["gamma_r_rx_rad"]) / DEG_TO_RAD for r in end_hold)
    err = errs[len(errs) // 2]
    test.assertLess(err, 1.0, f"gamma^r did not follow gamma^l: {err:.2f} deg")
    # B rises on the push beyond reach, and gamma^r holds while it is up.
    b_up = [r for r in remote if push[0] <= r["t_s"] <= push[1] + 1.0 and r["b"] == 1]
    test.assertTrue(b_up, "B never rose on the push beyond reach")
    # The true angle holds while B = 1 (the whole episode: B is latched for one push).
    spread = (max(r["gamma_true_rad"] for r in b_up) - min(r["gamma_true_rad"] for r in b_up)) / DEG_TO_RAD
    test.assertLess(spread, 1.0, f"the object moved {spread:.2f} deg while B = 1")
    test.assertTrue(any(r["b_rx"] == 1 for r in local), "the local station never received B = 1")
    # f_k within the band (f_d +- 1.5 N by default) for 95% of the holding iterations; the
    # object is never dropped. f_d and the band are the run's own (remote_schema.json).
    holding_level = remote_side.schema.level("grasp_state", "holding")
    hold = [r for r in remote if r["grasp_state"] == holding_level]
    test.assertGreater(len(hold), 100, "the grasp was not held")
    in_band = sum(remote_side.schema.in_force_band(r["fk_n"]) for r in hold) / len(hold)
    test.assertGreaterEqual(in_band, 0.95, f"f_k in band only {100 * in_band:.1f}% of iterations")
    # What the object feels (the simulator's truth), not only what the pads report.
    # The station's own figure (remote_summary.json), one definition of the band.
    true_in_band = rsum["grasp"]["truth"]["grip_within_fd_1p5_fraction"]
    test.assertGreaterEqual(true_in_band, 0.95, f"true grip in band only {100 * true_in_band:.1f}% of iterations")
    test.assertFalse(any(r["object_dropped"] for r in remote), "object dropped")
    return local, remote, lsum, rsum
