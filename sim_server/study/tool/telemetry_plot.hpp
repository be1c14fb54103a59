#pragma once
// Overlays the telemetry of several runs in one PNG with gnuplot (a subprocess, pngcairo):
// suspension compression per wheel, forward speed, and normal force per wheel over time.
#include <string>
#include <vector>

#include "sim_server/study/report.hpp"
#include "sim_server/util/result.hpp"

namespace tunesim {

// The Error says what failed (gnuplot missing, cannot write the file, ...).
Result<void> plot_telemetry(const std::string& png_path, const std::string& title, const std::vector<TelemetryRun>& runs);

}  // namespace tunesim
