#pragma once
// The local side built one way for local_station, telemanip_sim, the benchmarks and the tests.
// Two steps, so that a program checks everything before it creates any file or socket:
// prepare_local() checks the options on the device it is given (sim::prepare_simulated_local
// gives it the simulated PHANTOM joint); make_local() puts the station on the caller's link and
// recorder. Whoever runs the loop steps a simulated device itself (step_local below).
#include <memory>
#include <string>

#include "telemanip/common/csv_recorder.hpp"
#include "telemanip/local/haptic_device.hpp"
#include "telemanip/local/local_options.hpp"
#include "telemanip/local/local_station.hpp"
#include "telemanip/protocol/link.hpp"

namespace telemanip::local {

struct LocalParts {
  LocalStationConfig config;  // the options resolved (the wall stiffness checked on this device)
  std::string operator_profile;
  double rate_hz = 1000.0;  // control loop and command rate [Hz]
  double dt_s = 0.001;      // 1 / rate_hz [s]
  // Configured for dt_s and active.
  std::unique_ptr<HapticDevice> device;
  HapticSimulation* simulation = nullptr;  // the same device when it is simulated (its clock)
};

// Checks condition (3) (the option table has checked each option's range), checks the wall's
// sampled-spring passivity on the device, and configures and activates it; throws ConfigError
// with one line.
LocalParts prepare_local(LocalControlOptions options, std::unique_ptr<HapticDevice> device);

std::unique_ptr<LocalStation> make_local(LocalParts& parts, protocol::LocalLink& link, CsvRecorder* recorder);

// One loop period at now_ns: the station's tick, then the simulated device's period under the
// torque the tick wrote (if the device is simulated).
inline void step_local(LocalParts& parts, LocalStation& station, std::int64_t now_ns) {
  station.step(now_ns, parts.dt_s);
  if (parts.simulation) parts.simulation->step();
}

}  // namespace telemanip::local
