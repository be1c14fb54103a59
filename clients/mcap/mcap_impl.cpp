// The one translation unit that compiles the vendored MCAP library (third_party/mcap).
#define MCAP_IMPLEMENTATION
#include <mcap/reader.hpp>
#include <mcap/writer.hpp>
