#include "telemanip/local/local_assembly.hpp"

#include "telemanip/common/config_error.hpp"

namespace telemanip::local {

LocalParts prepare_local(LocalControlOptions options, std::unique_ptr<HapticDevice> device) {
  validate_local_control_options(options);
  LocalParts parts;
  parts.rate_hz = options.rate_hz;
  parts.dt_s = 1.0 / options.rate_hz;
  parts.operator_profile = options.operator_profile;
  parts.device = std::move(device);
  validate_wall_passivity(options, *parts.device, parts.dt_s);
  if (parts.device->configure(parts.dt_s) != DeviceStatus::kOk || parts.device->activate() != DeviceStatus::kOk) {
    throw ConfigError("haptic device '" + parts.device->name() + "' failed to configure/activate");
  }
  parts.config = options.station;
  parts.config.loop_period_s = parts.dt_s;
  return parts;
}

std::unique_ptr<LocalStation> make_local(LocalParts& parts, protocol::LocalLink& link, CsvRecorder* recorder) {
  return std::make_unique<LocalStation>(parts.config, *parts.device, link, recorder);
}

}  // namespace telemanip::local
