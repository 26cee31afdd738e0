#include "telemanip/remote/remote_assembly.hpp"

#include "telemanip/common/clock.hpp"
#include "telemanip/common/config_error.hpp"
#include "telemanip/devices/sdh2/sdh2_hand.hpp"

namespace telemanip::remote {

RemoteParts prepare_remote(RemoteControlOptions options) {
  finish_remote_control_options(options);
  return prepare_remote(load_object(options.object), options.station, options.hand);
}

RemoteParts prepare_remote(const ObjectSpec& object, RemoteStationConfig config, const MujocoHandParams& hand) {
  RemoteParts parts{object, config, std::make_unique<MujocoHand>(object, hand), nullptr};
  if (parts.hand->configure(kServoPeriodS) != HandStatus::kOk || parts.hand->activate() != HandStatus::kOk) {
    throw ConfigError("hand '" + parts.hand->name() + "' failed to configure/activate");
  }
  parts.config.pregrasp = parts.hand->pregrasp_pose();
  return parts;
}

RemoteParts prepare_remote(RemoteControlOptions options, const RealHandOptions& real) {
  if (real.kind == "sim") return prepare_remote(std::move(options));
  if (real.kind != "sdh2") throw ConfigError("--hand " + real.kind + ": expected sim or sdh2");
  finish_remote_control_options(options);
  devices::Sdh2HandConfig cfg =
      real.config_file.empty() ? devices::Sdh2HandConfig{} : devices::load_sdh2_hand_config(real.config_file);
  if (!real.sdh2_port.empty()) cfg.sdh2_port = real.sdh2_port;
  if (!real.dsa_port.empty()) cfg.dsa_port = real.dsa_port;
  static MonotonicClock clock;  // the drivers' threads outlive no program
  auto driver = std::make_unique<devices::Sdh2Hand>(cfg, clock);
  if (driver->configure(kServoPeriodS) != HandStatus::kOk || driver->activate() != HandStatus::kOk) {
    throw ConfigError(std::string(driver->start_error()) + " (" + driver->name() + ")");
  }
  RemoteParts parts;
  parts.object.name = "unknown";
  parts.object.shape = "unknown (a real hand)";
  parts.config = options.station;
  parts.config.pregrasp = cfg.pregrasp();
  parts.config.pregrasp_tilt_rad = parts.config.pregrasp[0].proximal_rad + parts.config.pregrasp[0].distal_rad;
  parts.driver = std::move(driver);
  return parts;
}

std::unique_ptr<RemoteStation> make_remote(RemoteParts& parts, protocol::RemoteLink& link, CsvRecorder* recorder) {
  // A real hand has no truth; the simulated hand is also the station's SimulationTruth.
  if (parts.driver) return std::make_unique<RemoteStation>(parts.config, *parts.driver, nullptr, link, recorder);
  return std::make_unique<RemoteStation>(parts.config, *parts.hand, parts.hand.get(), link, recorder);
}

}  // namespace telemanip::remote
