// The HD API double (hd_double.hpp says what it simulates). One device, one scheduler. The
// servo thread holds the state's mutex for a whole tick (callbacks, then physics), so HD calls
// made from a callback take no lock; calls from other threads lock it.
#include "hd_double/hd_double.hpp"

#include <HD/hd.h>
#include <pthread.h>
#include <sched.h>
#include <time.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "telemanip/sim/operator_profile.hpp"
#include "telemanip/sim/simulated_haptic_device.hpp"

namespace hd_double {

namespace {

constexpr HHD kHandle = 1;
constexpr double kDt = 0.001;  // the servo tick [s]
constexpr std::size_t kMaxCallbacks = 16;
constexpr std::size_t kMaxErrors = 32;
constexpr double kUncalibratedOffsetRad = 0.3;  // relative encoders read this far off until calibrated

// A rotor under a constant load: joints 1-2 (gravity on the arm) and the gimbal.
struct Rotor {
  double inertia, damping, load_nm;
  double q = 0.0, qd = 0.0;
  void step(double torque_nm) {
    qd += kDt * (torque_nm + load_nm - damping * qd) / inertia;
    q += kDt * qd;
  }
};

// Joints 1-2: inertia [kg m^2], damping [Nm s/rad], gravity's load [Nm]; the gimbal unloaded.
constexpr std::array<Rotor, 2> kArmAtRest{{{4e-3, 0.01, -0.10}, {4e-3, 0.01, -0.06}}};
constexpr std::array<Rotor, 3> kGimbalAtRest{{{1e-4, 1e-4, 0.0}, {1e-4, 1e-4, 0.0}, {1e-4, 1e-4, 0.0}}};

struct Callback {
  HDSchedulerCallback fn = nullptr;
  void* data = nullptr;
  HDushort priority = 0;
  bool active = false;
  bool synchronous = false;
  bool ran = false;  // a synchronous one has run
};

struct Device {
  Config config;
  std::unique_ptr<telemanip::sim::SimulatedHapticDevice> base;
  std::array<Rotor, 2> arm = kArmAtRest;
  std::array<Rotor, 3> gimbal = kGimbalAtRest;
  bool initialised = false;
  bool forces_enabled = false;
  bool calibrated = true;
  unsigned calibration_status = HD_CALIBRATION_OK;
  bool in_frame = false;
  bool stopped_calling = false;
  std::array<double, 3> joint_cmd_mnm{}, gimbal_cmd_mnm{};      // set in the current frame
  std::array<double, 3> joint_motor_mnm{}, gimbal_motor_mnm{};  // acting (held between frames)
  std::array<HDErrorInfo, kMaxErrors> errors{};
  std::size_t error_count = 0;
  std::array<Callback, kMaxCallbacks> callbacks{};
  std::size_t next_injection = 0;
  bool overrun_pending = false;
  Truth truth;
  // The scheduler thread.
  std::thread thread;
  std::atomic<bool> running{false};
};

std::mutex g_mutex;
std::condition_variable g_sync_done;
Device g_device;
thread_local bool t_servo = false;  // this thread is running a servo tick (it holds g_mutex)

// Locks unless the caller is the servo tick itself.
class Guard {
 public:
  Guard() {
    if (!t_servo) lock_.emplace(g_mutex);
  }

 private:
  std::optional<std::unique_lock<std::mutex>> lock_;
};

void push_error(HDerror code, int internal = 0) {
  Device& d = g_device;
  if (d.error_count < kMaxErrors) d.errors[d.error_count++] = HDErrorInfo{code, internal, kHandle};
}

void reset_device(const Config& config) {
  Device& d = g_device;
  d.config = config;
  d.initialised = false;
  d.base = std::make_unique<telemanip::sim::SimulatedHapticDevice>(
      telemanip::sim::OperatorProfile::from_name_or_file(config.operator_profile), config.fk_scale);
  d.base->configure(kDt);
  d.base->activate();
  d.arm = kArmAtRest;
  d.gimbal = kGimbalAtRest;
  d.forces_enabled = false;
  d.calibration_status = config.calibration_at_start;
  d.calibrated = config.calibration_at_start == HD_CALIBRATION_OK;
  d.in_frame = false;
  d.stopped_calling = false;
  d.joint_cmd_mnm = {};
  d.gimbal_cmd_mnm = {};
  d.joint_motor_mnm = {};
  d.gimbal_motor_mnm = {};
  d.error_count = 0;
  d.callbacks = {};
  d.next_injection = 0;
  d.overrun_pending = false;
  d.truth = Truth{};
  std::stable_sort(d.config.injections.begin(), d.config.injections.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
}

void apply(Injection what) {
  Device& d = g_device;
  switch (what) {
    case Injection::kDeviceFault:
      push_error(HD_DEVICE_FAULT);
      break;
    case Injection::kCommError:
      push_error(HD_COMM_ERROR);
      break;
    case Injection::kWarmMotors:
      push_error(HD_WARM_MOTORS);
      break;
    case Injection::kCalibrationLost:
      d.calibrated = false;
      d.calibration_status = HD_CALIBRATION_NEEDS_UPDATE;
      break;
    case Injection::kOverrun:
      d.overrun_pending = true;
      break;
    case Injection::kRelease:
      d.base->set_handle_released(true);
      break;
    case Injection::kRegrip:
      d.base->set_handle_released(false);
      break;
    case Injection::kStopCalling:
      d.stopped_calling = true;
      break;
  }
}

// One tick of the device: due injections, the callbacks (unless stopped), then physics.
void tick_locked() {
  Device& d = g_device;
  while (d.next_injection < d.config.injections.size() &&
         d.config.injections[d.next_injection].first <= d.truth.t_s + 1e-9) {
    apply(d.config.injections[d.next_injection++].second);
  }
  if (d.overrun_pending) {
    d.overrun_pending = false;
    if (!d.config.manual_clock)
      std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(d.config.overrun_ms));
    push_error(HD_TIMER_ERROR);
  }
  if (!d.stopped_calling) {
    // Highest priority first, in scheduling order among equals (an insertion sort: no
    // allocation on the servo thread, where std::stable_sort would take a buffer).
    std::array<std::size_t, kMaxCallbacks> order{};
    for (std::size_t i = 0; i < kMaxCallbacks; ++i) {
      std::size_t j = i;
      for (; j > 0 && d.callbacks[order[j - 1]].priority < d.callbacks[i].priority; --j) order[j] = order[j - 1];
      order[j] = i;
    }
    for (std::size_t i : order) {
      Callback& c = d.callbacks[i];
      if (!c.active) continue;
      const HDCallbackCode code = c.fn(c.data);
      if (c.synchronous) {
        c.active = false;
        c.ran = true;
      } else if (code == HD_CALLBACK_DONE) {
        c.active = false;
      }
    }
  }
  // Physics: the motors act with what the last frame set, while forces are enabled.
  const double base_nm = d.forces_enabled ? d.joint_motor_mnm[0] * 1e-3 : 0.0;
  d.base->write(base_nm);
  d.truth.gamma_target_rad = d.base->gamma_target_rad();
  d.truth.operator_torque_nm = d.base->operator_torque_nm();
  d.base->step();
  for (int j = 0; j < 2; ++j) d.arm[j].step(d.forces_enabled ? d.joint_motor_mnm[j + 1] * 1e-3 : 0.0);
  for (int j = 0; j < 3; ++j) d.gimbal[j].step(d.forces_enabled ? d.gimbal_motor_mnm[j] * 1e-3 : 0.0);
  Truth& t = d.truth;
  t.t_s += kDt;
  ++t.ticks;
  double q = 0.0;
  d.base->read(q);
  t.q_rad[0] = q;
  t.q_rad[1] = d.arm[0].q;
  t.q_rad[2] = d.arm[1].q;
  for (int j = 0; j < 3; ++j) t.gimbal_rad[j] = d.gimbal[j].q;
  t.qd_rad_s = d.base->velocity_rad_s();
  t.base_torque_nm = base_nm;
  t.forces_enabled = d.forces_enabled;
  t.calibrated = d.calibrated;
  t.handle_released = d.base->handle_released();
}

void tick() {
  std::unique_lock lock(g_mutex);
  t_servo = true;
  tick_locked();
  t_servo = false;
  lock.unlock();
  g_sync_done.notify_all();
}

void scheduler_thread() {
  // OpenHaptics' servo thread runs at a real-time priority; so does the double's where the
  // host allows it (else it runs as a normal thread, and a loaded host can stall it).
  sched_param priority{};
  priority.sched_priority = 80;
  pthread_setschedparam(pthread_self(), SCHED_FIFO, &priority);
  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  while (g_device.running.load()) {
    next.tv_nsec += 1'000'000;
    if (next.tv_nsec >= 1'000'000'000) {
      next.tv_nsec -= 1'000'000'000;
      ++next.tv_sec;
    }
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
    tick();
  }
}

bool state_call_outside_frame() {
  if (g_device.in_frame) return false;
  ++g_device.truth.frames_outside_begin_end;
  return true;
}

Injection injection_named(const std::string& name) {
  static const std::pair<const char*, Injection> kNames[] = {{"device_fault", Injection::kDeviceFault},
                                                             {"comm_error", Injection::kCommError},
                                                             {"warm_motors", Injection::kWarmMotors},
                                                             {"calibration_lost", Injection::kCalibrationLost},
                                                             {"overrun", Injection::kOverrun},
                                                             {"release", Injection::kRelease},
                                                             {"regrip", Injection::kRegrip},
                                                             {"stop_calling", Injection::kStopCalling}};
  for (const auto& [n, i] : kNames) {
    if (name == n) return i;
  }
  throw std::invalid_argument("TELEMANIP_HD_DOUBLE: unknown injection '" + name + "'");
}

}  // namespace

const char* to_string(Injection i) {
  switch (i) {
    case Injection::kDeviceFault:
      return "device_fault";
    case Injection::kCommError:
      return "comm_error";
    case Injection::kWarmMotors:
      return "warm_motors";
    case Injection::kCalibrationLost:
      return "calibration_lost";
    case Injection::kOverrun:
      return "overrun";
    case Injection::kRelease:
      return "release";
    case Injection::kRegrip:
      return "regrip";
    case Injection::kStopCalling:
      return "stop_calling";
  }
  return "?";
}

void configure(const Config& config) {
  std::lock_guard lock(g_mutex);
  reset_device(config);
}

Config config_from_environment() {
  Config c;
  const char* env = std::getenv("TELEMANIP_HD_DOUBLE");
  if (!env) return c;
  std::stringstream items(env);
  std::string item;
  while (std::getline(items, item, ';')) {
    if (item.empty()) continue;
    const auto eq = item.find('=');
    if (eq == std::string::npos) throw std::invalid_argument("TELEMANIP_HD_DOUBLE: '" + item + "' is not KEY=VALUE");
    const std::string key = item.substr(0, eq), value = item.substr(eq + 1);
    if (key == "operator") {
      c.operator_profile = value;
    } else if (key == "fk_scale") {
      c.fk_scale = std::stod(value);
    } else if (key == "overrun_ms") {
      c.overrun_ms = std::stod(value);
    } else if (key == "calibration") {
      if (value == "ok") {
        c.calibration_at_start = HD_CALIBRATION_OK;
      } else if (value == "update") {
        c.calibration_at_start = HD_CALIBRATION_NEEDS_UPDATE;
      } else if (value == "manual") {
        c.calibration_at_start = HD_CALIBRATION_NEEDS_MANUAL_INPUT;
      } else {
        throw std::invalid_argument("TELEMANIP_HD_DOUBLE: calibration must be ok, update or manual");
      }
    } else if (key == "inject") {
      std::stringstream list(value);
      std::string one;
      while (std::getline(list, one, ',')) {
        const auto at = one.find('@');
        if (at == std::string::npos)
          throw std::invalid_argument("TELEMANIP_HD_DOUBLE: '" + one + "' is not NAME@SECONDS");
        c.injections.emplace_back(std::stod(one.substr(at + 1)), injection_named(one.substr(0, at)));
      }
    } else {
      throw std::invalid_argument("TELEMANIP_HD_DOUBLE: unknown key '" + key + "'");
    }
  }
  return c;
}

void run_frames(int n) {
  for (int i = 0; i < n; ++i) tick();
}

void inject(Injection what) {
  Guard guard;
  apply(what);
}

Truth truth() {
  Guard guard;
  Truth t = g_device.truth;  // the physics as of the last tick; the switches as of now
  t.forces_enabled = g_device.forces_enabled;
  t.calibrated = g_device.calibrated;
  return t;
}

}  // namespace hd_double

using hd_double::Device;
using hd_double::g_device;

extern "C" {

HHD hdInitDevice(HDstring) {
  hd_double::Guard guard;
  if (g_device.initialised) {
    hd_double::push_error(HD_DEVICE_ALREADY_INITIATED);
    return HD_INVALID_HANDLE;
  }
  if (!g_device.base) hd_double::reset_device(hd_double::config_from_environment());
  g_device.initialised = true;
  return hd_double::kHandle;
}

void hdDisableDevice(HHD) {
  hdStopScheduler();
  hd_double::Guard guard;
  g_device.initialised = false;
  g_device.forces_enabled = false;
  g_device.base.reset();  // the next hdInitDevice starts a fresh device (and reads the environment)
}

void hdMakeCurrentDevice(HHD) {}

void hdBeginFrame(HHD) {
  hd_double::Guard guard;
  if (g_device.in_frame) hd_double::push_error(HD_ILLEGAL_BEGIN);
  g_device.in_frame = true;
  g_device.joint_cmd_mnm = {};
  g_device.gimbal_cmd_mnm = {};
}

void hdEndFrame(HHD) {
  hd_double::Guard guard;
  if (!g_device.in_frame) {
    hd_double::push_error(HD_ILLEGAL_END);
    return;
  }
  g_device.in_frame = false;
  g_device.joint_motor_mnm = g_device.joint_cmd_mnm;
  g_device.gimbal_motor_mnm = g_device.gimbal_cmd_mnm;
  ++g_device.truth.frames;
  for (int j = 0; j < 3; ++j) g_device.truth.commanded_joint_torque_mnm[j] = g_device.joint_cmd_mnm[j];
}

HDErrorInfo hdGetError(void) {
  hd_double::Guard guard;
  if (g_device.error_count == 0) return HDErrorInfo{HD_SUCCESS, 0, hd_double::kHandle};
  return g_device.errors[--g_device.error_count];  // the most recent first
}

HDstring hdGetErrorString(HDerror code) {
  switch (code) {
    case HD_SUCCESS:
      return "no error";
    case HD_WARM_MOTORS:
      return "the motors are over temperature";
    case HD_EXCEEDED_MAX_FORCE:
      return "the force exceeded the device's maximum";
    case HD_EXCEEDED_MAX_VELOCITY:
      return "the device exceeded its velocity limit";
    case HD_DEVICE_FAULT:
      return "device fault";
    case HD_COMM_ERROR:
      return "communication error with the device";
    case HD_TIMER_ERROR:
      return "the servo loop missed its tick";
    case HD_ILLEGAL_BEGIN:
      return "hdBeginFrame inside a frame";
    case HD_ILLEGAL_END:
      return "hdEndFrame outside a frame";
    default:
      return "HD error";
  }
}

void hdEnable(HDenum cap) {
  hd_double::Guard guard;
  if (cap == HD_FORCE_OUTPUT) g_device.forces_enabled = true;
}

void hdDisable(HDenum cap) {
  hd_double::Guard guard;
  if (cap == HD_FORCE_OUTPUT) {
    g_device.forces_enabled = false;
    g_device.joint_motor_mnm = {};
    g_device.gimbal_motor_mnm = {};
  }
}

HDboolean hdIsEnabled(HDenum cap) {
  hd_double::Guard guard;
  return cap == HD_FORCE_OUTPUT && g_device.forces_enabled ? HD_TRUE : HD_FALSE;
}

void hdGetDoublev(HDenum pname, HDdouble* p) {
  hd_double::Guard guard;
  Device& d = g_device;
  const double offset = d.calibrated ? 0.0 : hd_double::kUncalibratedOffsetRad;
  switch (pname) {
    case HD_CURRENT_JOINT_ANGLES:
      if (hd_double::state_call_outside_frame()) return;
      for (int j = 0; j < 3; ++j) p[j] = d.truth.q_rad[j] + offset;
      return;
    case HD_CURRENT_GIMBAL_ANGLES:
      if (hd_double::state_call_outside_frame()) return;
      for (int j = 0; j < 3; ++j) p[j] = d.truth.gimbal_rad[j];
      return;
    case HD_LAST_JOINT_TORQUE:
      for (int j = 0; j < 3; ++j) p[j] = d.joint_motor_mnm[j];
      return;
    case HD_NOMINAL_MAX_FORCE:
      p[0] = 37.5;  // N, Premium 1.5 High Force
      return;
    case HD_NOMINAL_MAX_CONTINUOUS_FORCE:
      p[0] = 8.5;  // N
      return;
    case HD_SOFTWARE_VELOCITY_LIMIT:
      p[0] = 1000.0;  // mm/s
      return;
    case HD_MOTOR_TEMPERATURE:
      for (int j = 0; j < 6; ++j) p[j] = 0.2;  // 0..1 of the limit
      return;
    default:
      hd_double::push_error(HD_INVALID_ENUM);
  }
}

void hdGetIntegerv(HDenum pname, HDint* p) {
  hd_double::Guard guard;
  switch (pname) {
    case HD_CALIBRATION_STYLE:
      p[0] = g_device.config.calibration_at_start == HD_CALIBRATION_NEEDS_UPDATE ? HD_CALIBRATION_AUTO
                                                                                 : HD_CALIBRATION_ENCODER_RESET;
      return;
    case HD_UPDATE_RATE:
    case HD_INSTANTANEOUS_UPDATE_RATE:
      p[0] = 1000;
      return;
    default:
      hd_double::push_error(HD_INVALID_ENUM);
  }
}

HDstring hdGetString(HDenum pname) {
  switch (pname) {
    case HD_DEVICE_MODEL_TYPE:
      return "PHANTOM Premium 1.5 High Force (HD API double)";
    case HD_DEVICE_SERIAL_NUMBER:
      return "DOUBLE-0001";
    default:
      return "";
  }
}

void hdSetDoublev(HDenum pname, const HDdouble* p) {
  hd_double::Guard guard;
  if (hd_double::state_call_outside_frame()) return;
  switch (pname) {
    case HD_CURRENT_JOINT_TORQUE:
      for (int j = 0; j < 3; ++j) g_device.joint_cmd_mnm[j] = p[j];
      return;
    case HD_CURRENT_GIMBAL_TORQUE:
      for (int j = 0; j < 3; ++j) g_device.gimbal_cmd_mnm[j] = p[j];
      return;
    default:
      hd_double::push_error(HD_INVALID_ENUM);
  }
}

HDenum hdCheckCalibration(void) {
  hd_double::Guard guard;
  return g_device.calibrated ? HD_CALIBRATION_OK : g_device.calibration_status;
}

void hdUpdateCalibration(HDenum style) {
  hd_double::Guard guard;
  Device& d = g_device;
  const bool fits =
      (d.calibration_status == HD_CALIBRATION_NEEDS_UPDATE && style == HD_CALIBRATION_AUTO) ||
      (d.calibration_status == HD_CALIBRATION_NEEDS_MANUAL_INPUT && style == HD_CALIBRATION_ENCODER_RESET);
  if (fits) {
    d.calibrated = true;
    d.calibration_status = HD_CALIBRATION_OK;
  }
}

void hdStartScheduler(void) {
  if (g_device.config.manual_clock || g_device.running.exchange(true)) return;
  g_device.thread = std::thread(hd_double::scheduler_thread);
}

void hdStopScheduler(void) {
  if (!g_device.running.exchange(false)) return;
  if (g_device.thread.joinable()) g_device.thread.join();
}

void hdSetSchedulerRate(HDulong rate) {
  if (rate != 1000) {
    hd_double::Guard guard;
    hd_double::push_error(HD_INVALID_VALUE);
  }
}

HDSchedulerHandle hdScheduleAsynchronous(HDSchedulerCallback fn, void* data, HDushort priority) {
  hd_double::Guard guard;
  for (std::size_t i = 0; i < hd_double::kMaxCallbacks; ++i) {
    auto& c = g_device.callbacks[i];
    if (c.active) continue;
    c = hd_double::Callback{fn, data, priority, true, false, false};
    return i + 1;
  }
  hd_double::push_error(HD_SCHEDULER_FULL);
  return 0;
}

void hdScheduleSynchronous(HDSchedulerCallback fn, void* data, HDushort priority) {
  ++g_device.truth.synchronous_calls;
  if (g_device.config.manual_clock || !g_device.running.load()) {
    std::lock_guard lock(hd_double::g_mutex);
    hd_double::t_servo = true;
    fn(data);
    hd_double::t_servo = false;
    return;
  }
  std::unique_lock lock(hd_double::g_mutex);
  std::size_t slot = hd_double::kMaxCallbacks;
  for (std::size_t i = 0; i < hd_double::kMaxCallbacks; ++i) {
    if (!g_device.callbacks[i].active) {
      slot = i;
      break;
    }
  }
  if (slot == hd_double::kMaxCallbacks) {
    hd_double::push_error(HD_SCHEDULER_FULL);
    return;
  }
  g_device.callbacks[slot] = hd_double::Callback{fn, data, priority, true, true, false};
  hd_double::g_sync_done.wait(lock, [&] { return g_device.callbacks[slot].ran || !g_device.running.load(); });
}

void hdUnschedule(HDSchedulerHandle h) {
  hd_double::Guard guard;
  if (h >= 1 && h <= hd_double::kMaxCallbacks) g_device.callbacks[h - 1].active = false;
}

HDboolean hdWaitForCompletion(HDSchedulerHandle h, HDWaitCode) {
  hd_double::Guard guard;
  return h >= 1 && h <= hd_double::kMaxCallbacks && g_device.callbacks[h - 1].active ? HD_TRUE : HD_FALSE;
}

HDdouble hdGetSchedulerTimeStamp(void) {
  hd_double::Guard guard;
  return std::fmod(g_device.truth.t_s, 1.0);
}

}  // extern "C"
