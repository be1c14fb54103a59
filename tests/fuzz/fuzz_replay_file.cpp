// libFuzzer harness: replay files and journals (one chunk format; a journal may end without an
// END chunk) as LOAD and tunesim-replay read them: parse_recording, then every tick record of the
// history it accepted read back as the replay engine does.
#include <cstdint>
#include <variant>
#include <vector>

#include "sim_server/replay/replay_file.hpp"
#include "sim_server/replay/world_processors.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace tunesim;
  static const SnapshotRegistry registry = [] {
    SnapshotRegistry r;
    register_world_processors(r);
    return r;
  }();
  const std::vector<uint8_t> bytes(data, data + size);
  auto loaded = parse_recording(bytes, "fuzz.tsr", registry);
  if (!loaded.ok()) return 0;
  const History& h = loaded->recording.history;
  if (!h.active() || h.last_tick() <= h.first_tick()) return 0;
  History::Cursor c = h.cursor_at(h.first_tick() + 1);
  TickInputs in;
  for (uint64_t t = h.first_tick() + 1; t <= h.last_tick() && t < h.first_tick() + 100000; ++t) h.read(c, in);
  (void)h.values_at(h.last_tick());
  return 0;
}
