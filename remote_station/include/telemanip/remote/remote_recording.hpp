#pragma once
// --record on a remote station (remote_station, telemanip_sim): its events' channels and its
// resolved configuration (the "remote_config" metadata telemanip_replay decides with).
// Header-only: only the programs that link the recording include it.
#include "telemanip/recording/mcap_recording.hpp"
#include "telemanip/remote/remote_config_fields.hpp"
#include "telemanip/remote/remote_events.hpp"
#include "telemanip/remote/remote_station.hpp"

namespace telemanip::remote {

inline void record_remote_events(recording::McapRecording* recording, RemoteStation& station,
                                 EventQueue::FullPolicy policy = EventQueue::FullPolicy::kDrop) {
  EventQueue* q = recording::record_events(recording, "remote", remote_event_channels(), policy);
  if (q == nullptr) return;
  station.record_events(*q);
  recording->add_metadata("remote_config", {{"json", remote_config_json(station.config())}});
}

}  // namespace telemanip::remote
