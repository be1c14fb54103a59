// libFuzzer harness: a designer tuning TOML document (tuning files, SET_TUNING text) as
// parse_tuning_toml reads it; what it accepts is written back and must read again.
#include <cstdint>
#include <cstdlib>
#include <string>
#include <variant>

#include "sim_server/config/tuning_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace tunesim;
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto parsed = parse_tuning_toml(text, "fuzz.toml");
  if (!parsed.ok()) return 0;
  const std::string again = tuning_to_toml(*parsed);
  if (!parse_tuning_toml(again, "again.toml").ok()) std::abort();
  return 0;
}
