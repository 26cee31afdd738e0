#include "telemanip/local/local_events.hpp"

namespace telemanip::local {

namespace {
bool device(std::span<const std::uint8_t> b, JsonFields& f) {
  auto e = event_record<TickEvent>(b);
  visit_device_fields(e, f);
  return true;
}
bool controller(std::span<const std::uint8_t> b, JsonFields& f) {
  auto e = event_record<TickEvent>(b);
  visit_controller_fields(e, f);
  return true;
}
}  // namespace

std::vector<EventChannel> local_event_channels() {
  std::vector<EventChannel> c = LocalLinkRecorder::channels(kLocalCommandSent, kLocalFeedbackReceived,
                                                            "/local/command_sent", "/local/feedback_received");
  c.push_back({kLocalTick, "/local/device", "telemanip.local.Device", device});
  c.push_back({kLocalTick, "/local/controller", "telemanip.local.Controller", controller});
  return c;
}

}  // namespace telemanip::local
