#pragma once
// SIGINT / SIGTERM set a flag that the live views (watch, spy, frames, script) poll, so they
// stop cleanly (restoring the terminal) instead of dying mid-line.
namespace tunesim::cli {
void install_stop_signals();
bool stop_requested();
}  // namespace tunesim::cli
