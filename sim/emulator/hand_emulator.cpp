// hand_emulator: a Schunk SDH2 with its DSACON32m tactile controller, as the drivers see them
// over their lines, backed by the same MuJoCo hand and objects as the simulator. Each device
// is served on a pty (a stable symlink the driver opens, as it would /dev/ttyUSB0) or a TCP
// port, at the line's byte rate, with the firmware's reply formats, errors, boot delay and
// frame rate, and with the faults asked for. The simulator's truth (the object's true angle,
// the pads' true forces) is written here, on the emulator's side of the line, because a
// station across a serial line cannot have it. Nothing the drivers send changes the world
// except through the servo targets: the fixture is released when the emulator itself sees
// both pads hold the object.
#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdio>
#include <deque>
#include <filesystem>

#include "device_port.hpp"
#include "dsa_firmware.hpp"
#include "fault_plan.hpp"
#include "sdh2_firmware.hpp"
#include "telemanip/common/clock.hpp"
#include "telemanip/common/command_line.hpp"
#include "telemanip/common/config_error.hpp"
#include "telemanip/common/fixed_rate_loop.hpp"
#include "telemanip/common/json_writer.hpp"
#include "telemanip/common/option_table.hpp"
#include "telemanip/common/stop_signal.hpp"
#include "telemanip/common/units.hpp"
#include "telemanip/devices/sdh2/sdh2_protocol.hpp"
#include "telemanip/sim/mujoco_hand.hpp"
#include "telemanip/sim/object_spec.hpp"

using namespace telemanip;
using namespace telemanip::emulator;

namespace {

struct Options {
  std::string object = "box40", sdh2 = "pty:sdh2", dsa = "pty:dsa", out_dir = "emulator_out";
  double duration_s = 0.0;
  double dsa_boot_s = 8.0;
  double firmware_delay_ms = 3.0;
  double release_force_n = 4.0;
  double fault_every_s = 0.0;
  double tactile_noise_raw = 4.0;
  std::uint64_t seed = 1;
  std::uint64_t dsa_clock_start_ms = 0;
  std::vector<std::string> faults;
};

void add_options(OptionTable& t, Options& o) {
  t.group("hand_emulator");
  t.text("--object", o.object, "NAME|FILE", "the object between the fingers (as for telemanip_sim)");
  t.text("--sdh2", o.sdh2, "pty:LINK|tcp:HOST:PORT", "where the SDH2's ASCII protocol is served");
  t.text("--dsa", o.dsa, "pty:LINK|tcp:HOST:PORT", "where the DSACON32m's binary protocol is served");
  t.text("--out", o.out_dir, "DIR", "the truth (emulator_truth.csv) and the summary go here");
  t.number("--duration", o.duration_s, "s", Range::at_least(0), "stop after this long (0: on SIGINT/SIGTERM)");
  t.number("--dsa-boot-s", o.dsa_boot_s, "s", Range::closed(0, 30),
           "the DSACON32m is silent this long after power-up (the device: ~8 s)");
  t.number("--firmware-delay-ms", o.firmware_delay_ms, "ms", Range::closed(0, 100),
           "the SDH2's processing time per command");
  t.number("--release-force-n", o.release_force_n, "N", Range::open_closed(0, 20),
           "the fixture lets go when both pads press this hard for 0.2 s");
  t.number("--fault-every", o.fault_every_s, "s", Range::at_least(0),
           "the soak: one fault of each kind in turn, every this long (0: off)");
  t.number("--tactile-noise", o.tactile_noise_raw, "raw", Range::closed(0, 100), "texel noise, standard deviation");
  t.count("--seed", o.seed, "seeds the texel noise, the sensor bias and the line faults");
  t.count("--dsa-clock-start-ms", o.dsa_clock_start_ms,
          "the controller's ms clock at power-up (4294960000: it wraps 7 s in)");
}

constexpr std::array<int, 4> kPinchAxes = {1, 2, 5, 6};  // left proximal, distal; right proximal, distal

AxisValues start_pose(const remote::HandJoints& pregrasp) {
  AxisValues a{90.0, 0, 0, -90.0 + 30.0, 0, 0, 0};  // base at 90 deg: fingers 0 and 2 face each other
  a[1] = pregrasp[0].proximal_rad * kRadToDeg;
  a[2] = pregrasp[0].distal_rad * kRadToDeg;
  a[5] = pregrasp[1].proximal_rad * kRadToDeg;
  a[6] = pregrasp[1].distal_rad * kRadToDeg;
  return a;
}

// The firmware's reply to a command comes firmware_delay after the line's last byte arrived.
struct PendingReply {
  std::int64_t due_ns;
  std::string text;
};

class Emulator {
 public:
  Emulator(const Options& o, const sim::ObjectSpec& object, std::int64_t now_ns)
      : o_(o),
        hand_(object, hand_params(o)),
        sdh2_port_(o.sdh2, kByteNs115200, o.seed * 7 + 1),
        dsa_port_(o.dsa, kByteNs115200, o.seed * 7 + 2),
        firmware_(start_pose(hand_.pregrasp_pose())),
        dsa_(dsa_params(o), now_ns),
        start_ns_(now_ns) {
    if (hand_.configure(0.001) != remote::HandStatus::kOk || hand_.activate() != remote::HandStatus::kOk) {
      throw ConfigError("the simulated hand failed to start");
    }
    for (const auto& f : o.faults) plan_.push_back(parse_fault(f));
    if (o.fault_every_s > 0.0) {
      // Until the end of the run, or for a day when it runs until a signal.
      const auto soak = periodic_faults(o.fault_every_s, o.duration_s > 0.0 ? o.duration_s : 86400.0);
      plan_.insert(plan_.end(), soak.begin(), soak.end());
    }
    std::filesystem::create_directories(o.out_dir);
    truth_ = std::fopen((o.out_dir + "/emulator_truth.csv").c_str(), "w");
    if (!truth_) throw ConfigError("cannot write " + o.out_dir + "/emulator_truth.csv");
    fault_log_ = std::fopen((o.out_dir + "/emulator_faults.csv").c_str(), "w");
    if (!fault_log_) throw ConfigError("cannot write " + o.out_dir + "/emulator_faults.csv");
    std::fprintf(fault_log_, "t_s,device,kind,duration_s,rate\n");
    std::fprintf(truth_,
                 "t_s,gamma_true_rad,f1_true_n,f2_true_n,object_dropped,fixture_released,q_l1_rad,q_l2_rad,q_r1_rad,"
                 "q_r2_rad,slip1_true_mm_s,slip2_true_mm_s,sdh2_connected,dsa_connected,fault\n");
  }
  ~Emulator() {
    if (truth_) std::fclose(truth_);
    if (fault_log_) std::fclose(fault_log_);
  }

  const DevicePort& sdh2_port() const { return sdh2_port_; }
  const DevicePort& dsa_port() const { return dsa_port_; }

  void tick(std::int64_t now_ns) {
    apply_faults(now_ns);
    serve_sdh2(now_ns);
    serve_dsa(now_ns);
    // The physics: one 1 ms step per elapsed ms (at most 5 after a stall of this process).
    if (last_physics_ns_ < 0) last_physics_ns_ = now_ns - 1'000'000;
    int steps = 0;
    while (last_physics_ns_ + 1'000'000 <= now_ns && steps < 5) {
      last_physics_ns_ += 1'000'000;
      step_physics(last_physics_ns_);
      ++steps;
    }
    if (steps == 5) last_physics_ns_ = now_ns;  // a long stall: the world pauses with the process
    if (now_ns >= next_truth_ns_) {
      next_truth_ns_ = now_ns + 10'000'000;
      write_truth(now_ns);
    }
  }

  JsonObject summary(std::int64_t now_ns) const {
    JsonObject o;
    o.add("program", "hand_emulator")
        .add("duration_s", ns_to_s(now_ns - start_ns_))
        .add("hand", hand_.name())
        .add("sdh2_commands", firmware_.commands())
        .add("sdh2_error_replies", firmware_.errors_replied())
        .add("sdh2_connections", sdh2_port_.connections())
        .add("dsa_frames", dsa_.counters().frames)
        .add("dsa_commands", dsa_.counters().commands)
        .add("dsa_corrupted_frames", dsa_.counters().corrupted_frames)
        .add("dsa_connections", dsa_port_.connections())
        .add("faults_injected", static_cast<std::uint64_t>(next_fault_))
        .add("fixture_released_at_s", released_at_s_)
        .add("object_dropped", hand_.object_dropped())
        .add("final_gamma_true_rad", hand_.object_angle_rad());
    return o;
  }

 private:
  static sim::MujocoHandParams hand_params(const Options& o) {
    sim::MujocoHandParams p;
    p.seed = o.seed;
    p.patch.noise_raw = o.tactile_noise_raw;
    p.tactile_rate_hz = 100.0;  // images fresh at the controller's frame instants
    return p;
  }
  static DsaFirmwareParams dsa_params(const Options& o) {
    DsaFirmwareParams p;
    p.boot_s = o.dsa_boot_s;
    p.clock_start_ms = static_cast<std::uint32_t>(o.dsa_clock_start_ms);
    p.seed = o.seed;
    return p;
  }

  void serve_sdh2(std::int64_t now_ns) {
    sdh2_port_.service(now_ns);
    if (sdh2_port_.take_reconnected()) {
      lines_.reset();
      replies_.clear();
    }
    std::uint8_t buf[512];
    for (std::size_t n; (n = sdh2_port_.take_input(buf)) > 0;) {
      lines_.feed(std::span<const char>(reinterpret_cast<const char*>(buf), n), [&](std::string_view l, bool overlong) {
        std::string r = firmware_.handle(l, overlong);
        if (!r.empty()) {
          replies_.push_back({now_ns + static_cast<std::int64_t>(o_.firmware_delay_ms * 1e6), std::move(r)});
        }
      });
    }
    while (!replies_.empty() && replies_.front().due_ns <= now_ns) {
      sdh2_port_.send(replies_.front().text);
      replies_.pop_front();
    }
  }

  void serve_dsa(std::int64_t now_ns) {
    dsa_port_.service(now_ns);
    if (dsa_port_.take_reconnected()) dsa_.line_reset();
    std::uint8_t buf[512];
    for (std::size_t n; (n = dsa_port_.take_input(buf)) > 0;)
      dsa_.receive(std::span<const std::uint8_t>(buf, n), now_ns);
    std::array<devices::TactileFrame, 2> pads;
    hand_.read_tactile(pads[0], pads[1]);
    out_.clear();
    dsa_.tick(now_ns, dsa_port_.tx_idle(), pads, out_);
    if (!out_.empty()) dsa_port_.send(out_);
  }

  void step_physics(std::int64_t t_ns) {
    firmware_.tick(0.001);
    const AxisValues& sp = firmware_.setpoint_deg();
    remote::HandJoints q_d{};
    q_d[0] = {sp[1] * kDegToRad, sp[2] * kDegToRad};
    q_d[1] = {sp[5] * kDegToRad, sp[6] * kDegToRad};
    hand_.set_joint_targets(q_d);
    hand_.step(t_ns);
    remote::HandJoints q{};
    hand_.read_joints(q);
    AxisValues pos = sp, vel{};  // the axes outside the pinch follow their setpoints exactly
    const double qd[4] = {q[0].proximal_rad, q[0].distal_rad, q[1].proximal_rad, q[1].distal_rad};
    for (int i = 0; i < 4; ++i) {
      const int a = kPinchAxes[i];
      pos[a] = qd[i] * kRadToDeg;
      const double v = (pos[a] - last_pos_[a]) / 0.001;
      vel_[a] += 0.1 * (v - vel_[a]);  // ~10 ms low-pass of the encoder difference
      vel[a] = vel_[a];
    }
    last_pos_ = pos;
    firmware_.set_measured(pos, vel);
    watch_fixture(t_ns);
  }

  // The object rests in its fixture until the emulator sees both pads press on it.
  void watch_fixture(std::int64_t t_ns) {
    if (released_) return;
    const auto pads = hand_.pads_now();
    const bool pressed = pads[0].normal_force_n >= o_.release_force_n && pads[1].normal_force_n >= o_.release_force_n;
    if (!pressed) {
      pressed_since_ns_ = -1;
      return;
    }
    if (pressed_since_ns_ < 0) pressed_since_ns_ = t_ns;
    if (t_ns - pressed_since_ns_ < 200'000'000) return;
    hand_.mark_reference_orientation();
    hand_.release_fixture();
    released_ = true;
    released_at_s_ = ns_to_s(t_ns - start_ns_);
    spdlog::info("hand_emulator: both pads hold the object; fixture released at {:.2f} s", released_at_s_);
  }

  void apply_faults(std::int64_t now_ns) {
    const double t = ns_to_s(now_ns - start_ns_);
    while (next_fault_ < plan_.size() && plan_[next_fault_].at_s <= t) {
      start_fault(plan_[next_fault_], now_ns);
      ++next_fault_;
    }
    for (auto it = active_.begin(); it != active_.end();) {
      if (t >= it->at_s + it->duration_s) {
        end_fault(*it);
        it = active_.erase(it);
      } else {
        ++it;
      }
    }
  }

  void start_fault(const Fault& f, std::int64_t now_ns) {
    DevicePort& port = f.device == FaultDevice::kSdh2 ? sdh2_port_ : dsa_port_;
    spdlog::warn("hand_emulator: fault {} on {} for {:.1f} s{}", to_string(f.kind),
                 f.device == FaultDevice::kSdh2 ? "sdh2" : "dsa", f.duration_s,
                 f.rate > 0.0 ? fmt::format(" (rate {})", f.rate) : "");
    current_fault_ = static_cast<int>(f.kind) + 1 + (f.device == FaultDevice::kDsa ? 10 : 0);
    std::fprintf(fault_log_, "%.6f,%s,%s,%.3f,%.4f\n", ns_to_s(now_ns), f.device == FaultDevice::kSdh2 ? "sdh2" : "dsa",
                 to_string(f.kind), f.duration_s, f.rate);
    std::fflush(fault_log_);
    switch (f.kind) {
      case FaultKind::kClose:
        port.disconnect(now_ns, f.duration_s);
        return;  // ends by itself
      case FaultKind::kStall:
        port.faults.stalled = true;
        break;
      case FaultKind::kGarbage:
        port.faults.garbage_byte_probability = f.rate;
        break;
      case FaultKind::kDrop:
        port.faults.drop_byte_probability = f.rate;
        break;
      case FaultKind::kCrc:
        dsa_.faults.crc_error_probability = f.rate;
        break;
      case FaultKind::kRle:
        dsa_.faults.rle_error_probability = f.rate;
        break;
      case FaultKind::kError:
        firmware_.faults.error_replies = std::max(1, static_cast<int>(std::lround(f.rate * 100)));
        return;
      case FaultKind::kRefuse:
        firmware_.faults.refuse_mask = (1u << 1) | (1u << 2) | (1u << 5) | (1u << 6);
        break;
    }
    active_.push_back(f);
  }

  void end_fault(const Fault& f) {
    DevicePort& port = f.device == FaultDevice::kSdh2 ? sdh2_port_ : dsa_port_;
    port.faults = LineFaults{};
    if (f.kind == FaultKind::kCrc || f.kind == FaultKind::kRle) dsa_.faults = DsaFirmwareFaults{};
    if (f.kind == FaultKind::kRefuse) firmware_.faults.refuse_mask = 0;
    current_fault_ = 0;
  }

  void write_truth(std::int64_t now_ns) {
    const auto pads = hand_.pads_now();
    remote::HandJoints q{};
    hand_.read_joints(q);
    const auto slip = hand_.slip().speed_mm_s();
    std::fprintf(truth_, "%.6f,%.6f,%.4f,%.4f,%d,%d,%.6f,%.6f,%.6f,%.6f,%.3f,%.3f,%d,%d,%d\n", ns_to_s(now_ns),
                 released_ ? hand_.object_angle_rad() : 0.0, pads[0].normal_force_n, pads[1].normal_force_n,
                 hand_.object_dropped() ? 1 : 0, released_ ? 1 : 0, q[0].proximal_rad, q[0].distal_rad,
                 q[1].proximal_rad, q[1].distal_rad, slip[0], slip[1], sdh2_port_.connected() ? 1 : 0,
                 dsa_port_.connected() ? 1 : 0, current_fault_);
    if (++rows_ % 20 == 0) std::fflush(truth_);
  }

  Options o_;
  sim::MujocoHand hand_;
  DevicePort sdh2_port_, dsa_port_;
  Sdh2Firmware firmware_;
  DsaFirmware dsa_;
  devices::sdh2::LineAssembler lines_;
  std::deque<PendingReply> replies_;
  std::vector<std::uint8_t> out_;
  std::vector<Fault> plan_, active_;
  std::size_t next_fault_ = 0;
  int current_fault_ = 0;
  AxisValues last_pos_{}, vel_{};
  std::int64_t start_ns_, last_physics_ns_ = -1, next_truth_ns_ = 0, pressed_since_ns_ = -1;
  bool released_ = false;
  double released_at_s_ = -1.0;
  std::FILE* truth_ = nullptr;
  std::FILE* fault_log_ = nullptr;  // t_s on CLOCK_MONOTONIC, the stations' clock
  std::uint64_t rows_ = 0;
};

int run(int argc, char** argv) {
  CommandLine cli{"hand_emulator: an SDH2 and its DSACON32m on a pty or TCP, backed by the MuJoCo hand",
                  "hand_emulator"};
  Options o;
  OptionTable table;
  add_options(table, o);
  cli.add(table);
  cli.repeated("--fault", o.faults, "inject a fault: T:DEVICE:KIND[:DURATION[:RATE]] (repeatable; see fault_plan.hpp)");
  if (int rc = cli.parse(argc, argv); rc >= 0) return rc;
  for (const auto& f : o.faults) parse_fault(f);  // a bad spec stops here, before any file
  const auto object = sim::load_object(o.object);
  install_stop_signal_handlers();
  MonotonicClock clock;
  Emulator emu(o, object, clock.now_ns());
  spdlog::info("hand_emulator: SDH2 on {}{}, DSACON32m on {}{}, object '{}', truth in {}/emulator_truth.csv",
               emu.sdh2_port().address(),
               emu.sdh2_port().pty_path().empty() ? "" : " (" + emu.sdh2_port().pty_path() + ")",
               emu.dsa_port().address(),
               emu.dsa_port().pty_path().empty() ? "" : " (" + emu.dsa_port().pty_path() + ")", object.name, o.out_dir);
  std::fflush(stdout);
  FixedRateLoop loop(clock, 1'000'000);
  loop.start();
  const std::int64_t end_ns = o.duration_s > 0.0 ? clock.now_ns() + s_to_ns(o.duration_s) : INT64_MAX;
  std::int64_t now = clock.now_ns();
  while (!stop_requested() && now < end_ns) {
    loop.wait_next();
    now = clock.now_ns();
    emu.tick(now);
  }
  JsonObject s = emu.summary(now);
  s.add("loop", loop_lateness_json(loop.lateness(), loop.overruns()));
  write_text_file_atomically(o.out_dir + "/emulator_summary.json", s.str(2) + "\n");
  spdlog::info("hand_emulator: stopped after {:.1f} s",
               ns_to_s(now) - ns_to_s(end_ns == INT64_MAX ? now : end_ns) + o.duration_s);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return run_guarded("hand_emulator", [&] { return run(argc, argv); });
}
