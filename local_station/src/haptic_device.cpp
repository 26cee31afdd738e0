#include "telemanip/local/haptic_device.hpp"

namespace telemanip::local {

const char* to_string(DeviceStatus s) {
  switch (s) {
    case DeviceStatus::kOk:
      return "ok";
    case DeviceStatus::kNotActive:
      return "not_active";
    case DeviceStatus::kFault:
      return "fault";
    case DeviceStatus::kInvalidInput:
      return "invalid_input";
  }
  return "unknown";
}

}  // namespace telemanip::local
