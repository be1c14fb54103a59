// libFuzzer harness: an INPUT datagram as Server::on_input_bytes handles it before anything is
// queued for the sim thread: checked decode, client id check, value validation.
#include <cstdint>

#include "sim_server/app/message_validation.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace tunesim::app;
  tunesim::input_t in;
  if (!decode_input(data, size, in)) return 0;
  tunesim::Result<void> checked = validate_client_id("input_t", in.client_id);
  if (checked) checked = validate_input(in);
  if (checked && (in.events.size() > static_cast<size_t>(tunesim::input_t::MAX_EVENTS) || in.seq < 0)) __builtin_trap();
  return 0;
}
