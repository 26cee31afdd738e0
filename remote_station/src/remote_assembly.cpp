#include "telemanip/remote/remote_assembly.hpp"

#include "telemanip/common/clock.hpp"
#include "telemanip/common/config_error.hpp"
#include "telemanip/devices/sdh2/sdh2_hand.hpp"

namespace telemanip::remote {

RemoteParts prepare_real_remote(const RemoteControlOptions& options, const RealHandOptions& real) {
  if (real.kind != "sdh2") throw ConfigError("--hand " + real.kind + ": expected sim or sdh2");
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
  parts.config = options.station;
  parts.config.pregrasp = cfg.pregrasp();
  parts.config.pregrasp_tilt_rad = parts.config.pregrasp[0].proximal_rad + parts.config.pregrasp[0].distal_rad;
  parts.hand = std::move(driver);
  return parts;
}

std::unique_ptr<RemoteStation> make_remote(RemoteParts& parts, protocol::RemoteLink& link, CsvRecorder* recorder) {
  // A real hand has no truth and no world; a simulated one is both, read and told only.
  return std::make_unique<RemoteStation>(parts.config, *parts.hand, parts.simulation, parts.simulation, link, recorder);
}

}  // namespace telemanip::remote
