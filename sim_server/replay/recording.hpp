#pragma once
// A recorded session as held in memory and in replay files: header, history, keyframes.
#include <cstdint>
#include <string>
#include <vector>

#include "sim_server/replay/history.hpp"
#include "sim_server/replay/snapshot_processor.hpp"

namespace tunesim {

constexpr uint32_t kReplayFormatVersion = 1;

struct ComponentInfo {
  std::string name;
  uint32_t byte_size = 0;
  uint32_t layout_crc = 0;  // CRC-32 of the field names joined with '\n': changes with the layout
  bool operator==(const ComponentInfo&) const = default;
};
std::vector<ComponentInfo> component_table(const SnapshotRegistry& registry);
// Ok when the file's table matches the registry; else an Error naming the first mismatch.
Result<void> check_component_table(const std::vector<ComponentInfo>& file, const SnapshotRegistry& registry);

struct RecordingHeader {
  uint32_t format_version = kReplayFormatVersion;
  bool journal = false;                  // written incrementally (may end without an END chunk)
  double tick_dt_s = 0.001;
  uint32_t snapshot_interval_ticks = 100;
  uint64_t first_tick = 0;
  std::string track_name;
  std::string track_toml;                // the track file's text
  std::string build_fingerprint;         // compiler and version, flags, source revision
  std::vector<ComponentInfo> components;
};

struct Recording {
  RecordingHeader header;
  History history;
  KeyframeStore keyframes;  // always holds the keyframe of header.first_tick
};

// This build's fingerprint (TUNESIM_BUILD_FINGERPRINT at configure time).
const char* build_fingerprint();

// Where a recording's numbers came from: the target architecture and the sim path's math
// ("sleef-cinz-purec-u10+eigen-scalar", or "libm+eigen-simd" in a cost-comparison build), read from the "; arch A; math M" fields of a build fingerprint ("unknown" in files
// written before those fields existed).
struct BuildOrigin {
  std::string arch = "unknown";
  std::string math = "unknown";
};
BuildOrigin build_origin(const std::string& fingerprint);
// Whether this CPU has fused multiply-add (glibc's libm picks its code by this; SLEEF's does not).
bool cpu_has_fma();

}  // namespace tunesim
