#pragma once
// A haptic device whose own servo thread clocks the loop, as OpenHaptics' does: once per servo
// frame it reads the joint, calls tick() (the station's step: its read() and write() then see
// this frame), writes the torque and ends the frame. DeviceClockedRun drives it.
#include <cstdint>

namespace telemanip::local {

class ServoClockedDevice {
 public:
  using Tick = void (*)(void* context, std::int64_t now_ns);
  virtual ~ServoClockedDevice() = default;
  // Schedules the servo callback (again, after a re-arm); false if the device refused.
  virtual bool start_servo(Tick tick, void* context) = 0;
  // Main thread: is the callback still scheduled (hdWaitForCompletion)? It unschedules itself
  // when the device reports an error.
  virtual bool servo_scheduled() = 0;
  // Frames the callback has completed (any thread): the main thread's heartbeat.
  virtual std::uint64_t servo_frames() const = 0;
  // Main thread, the callback gone (done, or no longer called): forces off, and reads fail
  // with `reason` until the operator re-arms.
  virtual void servo_lost(const char* reason) = 0;
  // After a successful re-arm on the main thread's clock: the device wants its clock back.
  virtual bool wants_servo() const = 0;
  // End of the run: forces off, the callback unscheduled, the scheduler stopped.
  virtual void stop_servo() = 0;
  // How long without a new frame means the callback stopped [ns].
  virtual std::int64_t stall_ns() const = 0;
};

}  // namespace telemanip::local
