// libFuzzer harness: a track TOML document as load_track_file / the replay header read it.
#include <cstdint>
#include <string>

#include "sim_server/config/track_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  (void)tunesim::parse_track_toml(text, "fuzz.toml");
  return 0;
}
