#include "telemanip/remote/remote_telemetry.hpp"

namespace telemanip::remote {

namespace {
constexpr SummaryFieldSpec kRemoteSummary[] = {
    {"grasp.truth.tracking_vs_true_rms_rad", "rad",
     "RMS of gamma^l (as received) minus the simulator's true object angle, over the holding iterations with B = 0 "
     "(Aliaga et al.'s position tracking in free movement, as an error)"},
    {"grasp.truth.tracking_vs_true_final_rad", "rad", "the same at the last such iteration"},
    {"grasp.truth.grip_within_fd_1p5_fraction", "",
     "fraction of holding iterations with the true grip in f_d +- 1.5 N"},
    {"grasp.slip.alarms", "", "slips the tactile detector declared while holding"},
    {"grasp.slip.mu_hat_final", "",
     "the friction coefficient the Checker's cone assumed at the end (--mu until a slip)"},
    {"grasp.slip.true_events", "",
     "true slip events while holding: either pad sliding faster than 2 mm/s for at least 50 ms (simulator truth)"},
    {"grasp.slip.true_events_detected", "",
     "of those, the ones with an alarm from 0.3 s before their onset to 0.1 s after it"},
    {"grasp.slip.true_events_positive_push", "", "true slip events while the hand was rotating toward larger gamma"},
    {"grasp.slip.true_events_negative_push", "", "true slip events while the hand was rotating toward smaller gamma"},
    {"grasp.slip.true_angle_lost_max_rad", "rad", "largest change of the true angle within one true slip event"},
    {"grasp.slip.true_slipping_time_s", "s", "time while holding with either pad sliding faster than 2 mm/s"},
    {"grasp.slip.true_distance_mm", "mm", "distance slid while holding, by the faster pad"},
    {"port.energy_in_j", "J", "energy into the scheme's network at the remote port (wave, tdpa)"},
    {"port.energy_out_j", "J", "energy out of it at the remote port"},
    {"port.iterations_held_short", "", "tdpa: Checker iterations whose target the passivity controller held short"},
    {"port.drift_correction_fed_j", "J",
     "wave: energy the position correction fed to the Checker's spring (outside the wave channel's passivity)"},
    {"port.drift_correction_took_j", "J", "wave: energy the position correction took from it"},
    {"port.final_target_minus_gamma_l_rad", "rad", "the Checker's last target minus the last gamma^l received (drift)"},
};
}  // namespace

SchemaContext remote_schema_context(const RemoteStation& station, const std::string& object_name) {
  const auto& cfg = station.config();
  const auto& c = cfg.checker;
  return {"remote_station",
          {{"f_d_n", c.f_d_n},
           {"force_band_n", station.force_band_n()},
           {"alpha_rad", station.alpha_rad()},
           {"mu", c.mu},
           {"dgamma_rad", c.dgamma_rad},
           {"lambda_mm_per_n", c.lambda_mm_per_n},
           {"checker_period_s", cfg.checker_period_s},
           {"channel_period_s", cfg.channel_period_s},
           {"watchdog_timeout_s", cfg.watchdog_timeout_s}},
          {{"object", object_name}, {"estimator", to_string(cfg.estimator)}},
          kRemoteSummary};
}

}  // namespace telemanip::remote
