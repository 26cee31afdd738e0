#pragma once
// One servo tick of the robot's station, the same code in remote_station and in the
// virtual-time runner. Multi-rate, as in the paper's Fig. 1:
//   every Delta_r1 (1 ms):   the hand driver's cycle (a simulated world is stepped by the
//                            loop's owner before this step, never from here)
//   every Delta_r3 (10 ms):  take the newest command, watchdog, send feedback (the socket itself
//                            is drained every servo tick)
//   every Delta_r2 (50 ms):  tactile frame -> contacts -> grasp sequencer / Checker -> setpoint,
//                            only on a new frame (never twice on one) and not on one older than
//                            stale_frame_s; a slot missed by a stall is skipped, not caught up
// A fault the hand's driver latches (a pulled cable, a silent hand) is B = 1 both ways with the
// hand-fault flag in the feedback; nothing is decided or moved until the driver has re-armed,
// and then the last setpoint is posted again, so the fingers neither jump nor let go.
// Grasp acquisition (seed 004 stages a2-a3) before commands are accepted: close until both
// pads report contact, raise the force to f_d, record q(0), then hold and follow gamma^l.
#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

#include "telemanip/common/clock.hpp"
#include "telemanip/common/csv_recorder.hpp"
#include "telemanip/common/event_queue.hpp"
#include "telemanip/common/json_writer.hpp"
#include "telemanip/common/latency_histogram.hpp"
#include "telemanip/common/periodic_trigger.hpp"
#include "telemanip/common/units.hpp"
#include "telemanip/protocol/link.hpp"
#include "telemanip/remote/checker.hpp"
#include "telemanip/remote/contact_estimator.hpp"
#include "telemanip/remote/gamma_estimator.hpp"
#include "telemanip/remote/grasp_controller.hpp"
#include "telemanip/remote/grasp_sequencer.hpp"
#include "telemanip/remote/hand_driver.hpp"
#include "telemanip/remote/hand_simulation.hpp"
#include "telemanip/remote/holding_statistics.hpp"
#include "telemanip/remote/remote_events.hpp"
#include "telemanip/remote/remote_port.hpp"
#include "telemanip/remote/remote_station_config.hpp"
#include "telemanip/remote/sdh2_geometry.hpp"
#include "telemanip/remote/slip_detector.hpp"
#include "telemanip/remote/slip_statistics.hpp"
#include "telemanip/remote/telemetry_observer.hpp"

namespace telemanip::remote {

struct RemoteStatus {
  double t_s = 0.0;
  double gamma_l_rad = 0.0;
  double gamma_r_rad = 0.0;
  double gamma_true_rad = 0.0;
  double f_k_n = 0.0;
  double d_k_mm = 0.0;
  bool b = false;
  protocol::GraspState grasp = protocol::GraspState::kIdle;
  std::uint16_t flags = 0;
  bool dropped = false;
  BCause b_cause = BCause::kNone;
  double b_direction = 0.0;  // sign of the refused rotation while B = 1  // logged as its number: 0 none, 1 reach, 2
                             // friction cone, 3 no contact
  double beta1_rad = 0.0, beta2_rad = 0.0;
  double s_r = 0.0;
  double gamma_steps_rad = 0.0;
  double gamma_eq15_rad = 0.0;
  // Simulator truth (NaN for a real hand): the normal force each pad applies now [N], and the
  // reading's errors against the truth at the instant its frame was taken.
  double f1_true_n = NAN, f2_true_n = NAN;
  double f1_error_n = NAN, f2_error_n = NAN;    // measured - true [N]
  double p1_error_mm = NAN, p2_error_mm = NAN;  // |sensed - true centre of pressure| on the pad [mm]
  double psi_rad[2] = {NAN, NAN};
  bool slip_alarm = false;             // the detector saw a slip on this iteration's frame
  double slip_residual_rad = 0.0;      // the detector's residual (normals' turn - commanded)
  double mu_hat = 0.0;                 // the friction the cone assumes now
  bool hand_fault = false;             // the driver's fault is latched (hand_fault_reason says why)
  bool operator_device_fault = false;  // the operator's device is faulted: no rotation step
  const char* hand_fault_reason = "";
  std::uint64_t hand_faults = 0;   // faults latched so far
  std::uint64_t stale_frames = 0;  // Checker slots refused because the newest frame was too old
};

// What the newest Checker iteration read from the hand: both tactile frames, the joints and
// the contact each pad reports (for the console; the Checker has already used it).
struct HandReading {
  std::array<TactileFrame, 2> frames{};
  HandJoints q{};
  std::array<ContactEstimate, 2> contact{};
};

class RemoteStation {
 public:
  // truth and grasp_observer are null for a real hand; the truth is read for telemetry only,
  // and the observer is told each change of the grasp state (a simulator's fixture).
  RemoteStation(const RemoteStationConfig& cfg, HandDriver& hand, const SimulationTruth* truth,
                GraspObserver* grasp_observer, protocol::RemoteLink& link, CsvRecorder* recorder);

  // One servo period at now_ns.
  void step(std::int64_t now_ns);

  // --record: from now on each Checker iteration, each command taken, and every datagram the
  // link sends and receives are pushed into events (remote_events.hpp). Before the first step.
  void record_events(EventQueue& events);

  const RemoteStatus& status() const { return status_; }
  // The clock time of the first step [ns] (status().t_s counts from it; the CSV rows carry the clock).
  std::int64_t start_ns() const { return start_ns_; }
  const HandReading& last_reading() const { return reading_; }
  double f_d_n() const { return cfg_.checker.f_d_n; }
  const RemoteStationConfig& config() const { return cfg_; }
  double force_band_n() const;
  double alpha_rad() const { return grasp_.checker().alpha_rad(); }
  // Setpoints refused because they were not finite (the hand keeps the last finite one).
  std::uint64_t safe_stops() const { return safe_stops_; }
  std::uint64_t hand_errors() const { return hand_errors_; }
  // Checker slots that found no new tactile frame (skipped, not decided twice).
  std::uint64_t frames_reused() const { return frames_reused_; }
  const protocol::RemoteLink& link() const { return link_; }
  JsonObject summary(const LatencyHistogram& lateness, std::uint64_t overruns, double duration_s) const;

 private:
  void channel_tick(std::int64_t now_ns);
  void checker_tick(std::int64_t now_ns);
  void publish_status(const CheckerOutput& out, std::int64_t now_ns);
  void tell_grasp_observer(protocol::GraspState before);
  void apply(const HandJoints& q_d);
  void record(std::int64_t now_ns, const CheckerOutput& out, const HandJoints& q) {
    telemetry_.record(now_ns, out, q, status_, grasp_.estimator(), link_.receiver());
  }
  void supervise_hand(std::int64_t now_ns);
  void record_held_row(std::int64_t now_ns, bool faulted);
  void record_iteration(const GraspInput& in, const GraspDecision& d, protocol::GraspState before,
                        const TactileFrame (&frames)[2]);

  RemoteStationConfig cfg_;
  HandDriver& hand_;
  const SimulationTruth* truth_;
  GraspObserver* grasp_observer_;
  protocol::RemoteLink& link_;
  GraspController grasp_;  // the stages, the Checker, the estimator, the slip detector
  HandJoints q_d_{};
  std::int64_t start_ns_ = -1;
  PeriodicTrigger channel_schedule_{s_to_ns(cfg_.channel_period_s), PeriodicTrigger::AfterStall::kCatchUp};  // Delta_r3
  PeriodicTrigger checker_schedule_{s_to_ns(cfg_.checker_period_s),
                                    PeriodicTrigger::AfterStall::kReanchor};  // Delta_r2
  RemotePort port_;  // the scheme's remote half: the Checker's target, the feedback's port value
  bool have_command_ = false;
  bool operator_device_fault_ = false;  // the newest command's device-fault flag
  double gamma_l_rad_ = 0.0;
  std::int64_t last_command_rx_ns_ = 0;
  TelemetryObserver telemetry_;  // the CSV rows, the truth comparison, the holding and slip figures
  RemoteStatus status_;
  HandReading reading_;
  CheckerOutput last_out_{};
  std::uint64_t decided_sequence_ = 0;  // the tactile frame the Checker decided on last
  std::uint64_t frames_reused_ = 0;
  std::uint64_t iterations_waiting_for_hand_ = 0;          // decisions taken while the hand was behind q_d
  std::uint64_t iterations_held_for_operator_ = 0;         // decisions held: the operator's device faulted
  std::vector<double> fault_latched_s_, fault_cleared_s_;  // on the station clock (the summary)
  // Summary counters (the holding figures: telemetry_).
  std::uint64_t checker_iterations_ = 0;
  std::uint64_t watchdog_events_ = 0;
  std::uint64_t safe_stops_ = 0;
  std::uint64_t hand_errors_ = 0;
  double grasp_time_s_ = -1.0;
  EventQueue* events_ = nullptr;  // --record
  std::optional<RemoteLinkRecorder> link_recorder_;
};

}  // namespace telemanip::remote
