// libFuzzer harness: every message decoder, as the daemon and the clients call it
// (transport::decode_message, which walks the encoding against the schema before the generated
// decoder runs), and `tunesim spy`'s schema decoder. Properties, beyond "no crash, no sanitizer
// report": what decode_message accepts re-encodes to exactly the same bytes, and the spy decoder
// accepts exactly what the checked path accepts.
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

#include <tunesim/events_t.hpp>
#include <tunesim/frame_request_t.hpp>
#include <tunesim/frame_t.hpp>
#include <tunesim/input_ack_t.hpp>
#include <tunesim/input_t.hpp>
#include <tunesim/reply_t.hpp>
#include <tunesim/request_t.hpp>
#include <tunesim/state_t.hpp>
#include <tunesim/status_t.hpp>
#include <tunesim/tuning_t.hpp>

#include "msgs/lcm_schema.hpp"
#include "sim_server/transport/lcm_codec.hpp"

namespace {

template <class T>
int try_type(const uint8_t* data, size_t size) {
  T msg;
  if (!tunesim::transport::decode_message(data, size, msg)) return 0;
  const std::vector<uint8_t> again = tunesim::transport::encode_message(msg);
  if (again.size() != size || std::memcmp(again.data(), data, size) != 0) {
    // E.g. a string with a NUL inside: the generated decoder keeps the bytes after it, the
    // encoder stops at it (found by this harness; the checked path now rejects such strings).
    std::abort();
  }
  return 1;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace tunesim;
  int accepted = 0;
  accepted += try_type<input_t>(data, size);
  accepted += try_type<request_t>(data, size);
  accepted += try_type<frame_request_t>(data, size);
  accepted += try_type<state_t>(data, size);
  accepted += try_type<status_t>(data, size);
  accepted += try_type<events_t>(data, size);
  accepted += try_type<input_ack_t>(data, size);
  accepted += try_type<reply_t>(data, size);
  accepted += try_type<tuning_t>(data, size);
  accepted += try_type<frame_t>(data, size);
  std::string type;
  const bool spy_ok = msgs::tunesim_schema().decode(data, size, &type, 64).ok();
  // event_t and wheel_t are embedded types: spy decodes them too, no channel carries them alone.
  if (spy_ok != (accepted == 1) && type != "tunesim.event_t" && type != "tunesim.wheel_t") std::abort();
  if (accepted > 1) std::abort();  // fingerprints are distinct
  return 0;
}
