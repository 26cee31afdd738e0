#pragma once
// One tick of the operator's station, the same code in the real-time binary and in the
// virtual-time runner: service the link, read the device, run the controller, write the
// torque, send gamma^l, record telemetry. No allocation, no lock, no log inside step().
#include <atomic>
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>

#include "telemanip/common/csv_recorder.hpp"
#include "telemanip/common/json_writer.hpp"
#include "telemanip/common/latency_histogram.hpp"
#include "telemanip/common/periodic_trigger.hpp"
#include "telemanip/local/fault_latch.hpp"
#include "telemanip/local/haptic_device.hpp"
#include "telemanip/local/interaction_metrics.hpp"
#include "telemanip/local/local_events.hpp"
#include "telemanip/local/stability_detector.hpp"
#include "telemanip/local/teleoperation_controller.hpp"
#include "telemanip/local/torque_safety.hpp"
#include "telemanip/protocol/link.hpp"

namespace telemanip::local {

enum class LinkState : std::uint8_t { kWaiting = 0, kOk = 1, kLost = 2 };
const char* to_string(LinkState s);

struct LocalStationConfig {
  ControllerParams controller;
  double link_timeout_s = 1.0;  // no valid feedback for longer -> LINK_LOST
  double log_rate_hz = 200.0;   // local.csv rows per second
  double tbar_l_s = 0.65;       // configured delay bounds (for the summary)
  double tbar_r_s = 0.65;
  double loop_period_s = 0.001;  // the tick the device's safety limits are sampled at [s]
  double rearm_ramp_s = 1.0;     // after the operator's re-arm the torque ramps up over this [s]
};

// What the 1 Hz status line and the summary show; written by step(), read elsewhere only
// through snapshot() copies taken on the loop thread.
struct LocalStatus {
  double t_s = 0.0;
  double gamma_l_rad = 0.0;
  double gamma_r_rad = 0.0;
  double tau_device_nm = 0.0;
  bool b = false;
  LinkState link = LinkState::kWaiting;
  protocol::GraspState grasp_state = protocol::GraspState::kIdle;
  std::uint16_t remote_flags = 0;
  double rtt_s = 0.0;                    // T^l + T^r of the newest feedback [s]
  bool device_fault = false;             // latched: torque 0 until the operator re-arms
  const char* device_fault_reason = "";  // why (a static string)
  double torque_gain = 1.0;              // the latch's factor on the torque: ramps after a re-arm
  std::uint64_t rearms_refused = 0;      // re-arm requests while the device was not healthy
};

// The round trip from a feedback's echo fields (protocol/messages.hpp).
using protocol::round_trip_ns;

class LocalStation {
 public:
  LocalStation(const LocalStationConfig& cfg, HapticDevice& device, protocol::LocalLink& link, CsvRecorder* recorder);

  // One loop tick at time now_ns [ns] (CLOCK_MONOTONIC in the binary, virtual in the runner).
  void step(std::int64_t now_ns, double dt_s);

  // --record: from now on every tick (the device, the controller) and every datagram the link
  // sends and receives are pushed into events (local_events.hpp). Before the first step.
  void record_events(EventQueue& events);

  // The operator's deliberate re-arm after a device fault (a key, SIGUSR1): any thread; taken
  // at the next tick, and only if the device is healthy by then.
  void request_rearm() { rearm_requested_.store(true, std::memory_order_relaxed); }

  const LocalStatus& status() const { return status_; }
  // The clock time of the first step [ns] (status().t_s counts from it; the CSV rows carry the clock).
  std::int64_t start_ns() const { return start_ns_; }
  const LatencyHistogram& round_trip() const { return rtt_hist_; }
  std::uint64_t link_lost_events() const { return link_lost_events_; }
  // Device errors that latched a fault (a released handle latches one too, but is no error).
  std::uint64_t device_errors() const { return faults_latched_ - releases_; }
  std::uint64_t controller_faults() const { return controller_faults_; }
  std::uint64_t faults_latched() const { return faults_latched_; }
  std::uint64_t rearms() const { return rearms_; }
  std::uint64_t coupling_restarts() const { return coupling_restarts_; }
  std::uint64_t handle_releases() const { return releases_; }
  double max_torque_step_nm() const { return max_torque_step_nm_; }
  const protocol::LocalLink& link() const { return link_; }
  const StabilityDetector& stability() const { return stability_; }

  // local_summary.json content (loop lateness is the caller's: it owns the loop).
  JsonObject summary(const LatencyHistogram& lateness, std::uint64_t overruns, double duration_s) const;

 private:
  void take_feedback();
  // Reads the device, latching a fault; false: no angle this tick (torque 0 already written).
  bool read_device(std::int64_t now_ns, double& q);
  // Latches a fault (at once, or fading for a released handle); the first reason stands.
  void trip(const char* reason, std::int64_t now_ns, bool fading);
  // The status line's view of the latch.
  void show_latch();
  void consider_rearm(std::int64_t now_ns);
  // The controller's torque through the latch's gain and the safety limits, written [Nm].
  double write_torque(std::int64_t now_ns, double q, double tau_nm);
  void send_command(std::int64_t now_ns, double gamma_l, double q, const ControllerOutput& out);
  LinkState supervise_link(std::int64_t now_ns);
  void judge(double q, double dt_s, const ControllerInput& in, const ControllerOutput& out);
  void record(std::int64_t now_ns, double q, const ControllerOutput& out);
  void record_tick(std::int64_t now_ns, double q, const ControllerOutput& out, bool device_ok);
  JsonObject port_json() const;

  LocalStationConfig cfg_;
  HapticDevice& device_;
  protocol::LocalLink& link_;
  CsvRecorder* recorder_;
  const SimulatedTelemetry* sim_telemetry_;  // null for a real device
  std::unique_ptr<TeleoperationController> controller_;
  LocalStatus status_;
  std::int64_t start_ns_ = -1;
  PeriodicTrigger log_schedule_;  // local.csv rows
  bool had_feedback_ = false;
  std::uint64_t link_lost_events_ = 0;
  std::uint64_t controller_faults_ = 0;
  FaultLatch latch_;
  TorqueSafety safety_;
  std::atomic<bool> rearm_requested_{false};
  std::uint64_t faults_latched_ = 0, rearms_ = 0, releases_ = 0, coupling_restarts_ = 0;
  double last_torque_nm_ = 0.0;      // written last tick [Nm]
  double max_torque_step_nm_ = 0.0;  // largest |change| between two ticks' torques while armed [Nm]
  std::uint64_t bad_echoes_ = 0;     // feedback whose echo fields give no valid round trip
  std::uint64_t b_ticks_ = 0;
  std::uint64_t ticks_ = 0;
  double tau_abs_sum_[2] = {0.0, 0.0};  // sum of |tau^l| over ticks with B = 0 / B = 1 [Nm]
  std::uint64_t tau_ticks_[2] = {0, 0};
  LatencyHistogram rtt_hist_{250'000};  // 0.25 ms bins, up to 5 s
  LatencyHistogram rtt_fine_{1'000};    // the same at 1 us resolution up to 20 ms (a LAN, loopback)
  LatencyHistogram hold_hist_{1'000};   // the remote's echo hold: 1 us bins, up to 20 ms
  ControllerOutput last_out_;
  EventQueue* events_ = nullptr;  // --record
  std::optional<LocalLinkRecorder> link_recorder_;
  double last_q_ = 0.0;
  StabilityDetector stability_;
  InteractionMetrics interaction_;
  struct PortReceived {
    double value = 0.0;
    std::int64_t send_ns = 0, receive_ns = 0;
    bool fresh = false;
  } port_rx_;                     // the newest feedback's port value, for the controller's next step
  double b_arrival_age_s_ = NAN;  // age of the feedback that just brought B = 1 (NaN otherwise)
};

}  // namespace telemanip::local
