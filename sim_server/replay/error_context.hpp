#pragma once
// An inner reader's Error passed outwards with where it happened in front of its message
// ("offset 120: KEYF: " + ...); field, value and range stay those of the inner site.
#include <string>
#include <utility>

#include "sim_server/util/result.hpp"

namespace tunesim {

inline Error with_context(const std::string& prefix, Error e) {
  e.message = prefix + e.message;
  return e;
}

}  // namespace tunesim
