// libFuzzer harness: the scripted client's text format (clients/cli/script_format.hpp).
#include <cstdint>
#include <string>

#include "clients/cli/script_format.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  (void)tunesim::cli::parse_script(text, "fuzz.tsim", "/nonexistent");
  return 0;
}
