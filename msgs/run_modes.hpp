#pragma once
// The run mode's one name table: request_t.mode / state_t.run_mode values (MODE_* in
// msgs/request_t.lcm) and the words that daemon options, the CLI and STATUS use for them.
// Header-only over the generated schema constants, so the sim path (core) shares it too.
#include <cstdint>
#include <optional>
#include <string_view>

#include <tunesim/wire_constants.hpp>

namespace tunesim::msgs {

struct RunModeName {
  int32_t mode;
  std::string_view name;
};
inline constexpr RunModeName kRunModeNames[] = {
    {wire::request_t::MODE_REALTIME, "realtime"},  // one tick per dt of wall time
    {wire::request_t::MODE_FACTOR, "factor"},      // one tick per dt / speed_factor
    {wire::request_t::MODE_MAX, "max"},            // no rate limit
};

// "realtime", "factor", "max"; "?" for a value that is not a run mode.
constexpr std::string_view run_mode_name(int32_t mode) {
  for (const RunModeName& m : kRunModeNames)
    if (m.mode == mode) return m.name;
  return "?";
}
constexpr std::optional<int32_t> run_mode_from_name(std::string_view name) {
  for (const RunModeName& m : kRunModeNames)
    if (m.name == name) return m.mode;
  return std::nullopt;
}

}  // namespace tunesim::msgs
