#pragma once
// SIGINT/SIGTERM set a flag the loops poll, so a run ends cleanly and writes its summary.

namespace telemanip {

void install_stop_signal_handlers();
bool stop_requested();
void request_stop();

}  // namespace telemanip
