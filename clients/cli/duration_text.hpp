#pragma once
// Durations and other decimal values in messages as people write them ("2 s", "0.05 s"),
// not std::to_string's fixed six decimals ("2.000000 s").
#include <cstdio>
#include <string>

namespace tunesim::cli {

inline std::string decimal_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace tunesim::cli
