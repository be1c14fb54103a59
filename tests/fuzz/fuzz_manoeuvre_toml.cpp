// libFuzzer harness: a manoeuvre TOML document as tunesim-eval and RUN_MANOEUVRE read it
// (parse_manoeuvre_toml); what loads must name only known metrics and keep its input keys in
// strictly increasing time, as the runner assumes.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "sim_server/config/manoeuvre_file.hpp"
#include "sim_server/study/metric_names.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto r = tunesim::parse_manoeuvre_toml(text, "fuzz.toml", "data/manoeuvres");
  if (r.ok()) {
    const tunesim::Manoeuvre* m = &r.value();
    if (m->metrics.empty()) std::abort();
    for (const auto& name : m->metrics)
      if (!tunesim::is_metric_name(name)) std::abort();
    for (size_t i = 1; i < m->inputs.size(); ++i)
      if (!(m->inputs[i].at_s > m->inputs[i - 1].at_s)) std::abort();
  }
  return 0;
}
