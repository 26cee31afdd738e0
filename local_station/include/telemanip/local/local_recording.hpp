#pragma once
// --record on a local station (local_station, telemanip_sim): its events' channels.
// Header-only: only the programs that link the recording include it.
#include "telemanip/local/local_events.hpp"
#include "telemanip/local/local_station.hpp"
#include "telemanip/recording/mcap_recording.hpp"

namespace telemanip::local {

inline void record_local_events(recording::McapRecording* recording, LocalStation& station,
                                EventQueue::FullPolicy policy = EventQueue::FullPolicy::kDrop) {
  if (EventQueue* q = recording::record_events(recording, "local", local_event_channels(), policy))
    station.record_events(*q);
}

}  // namespace telemanip::local
