#pragma once
// telemanip_replay --export DIR: a recording's telemetry rows written back as the run folder the
// programs write (local.csv / remote.csv, their schema files and the summaries), so that the
// figures and tools that read run folders (tools/plot_run.py, the README's scripts) read a
// recording too. The rows carry the CSV's own formatting (9 significant digits, nan where the
// message left a value out), so a recording of a run exports the run's CSVs byte for byte.
#include <string>
#include <vector>

namespace telemanip::remote {

// The files written, in order. Throws ConfigError with one line when DIR holds a file it would
// write (nothing is overwritten) or the recording has no rows.
std::vector<std::string> export_rows(const std::string& recording, const std::string& dir);

}  // namespace telemanip::remote
