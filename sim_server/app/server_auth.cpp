// The key that authenticates control messages (INPUT, REQUEST, FRAME_REQUEST) and signs what the
// daemon publishes. The checks are the intake's (intake.cpp); the crypto lives in transport/auth.
#include "sim_server/app/log.hpp"
#include "sim_server/app/server.hpp"

namespace tunesim::app {

Result<void> Server::init_auth() {
  if (options_.insecure) {
    log_warn("--insecure: INPUT / REQUEST / FRAME_REQUEST are NOT authenticated and nothing is signed; any "
             "process that reaches " + std::string(options_.transport.transport == "dds" ? "this DDS domain" : "this LCM group") +
             " can control the daemon");
    return {};
  }
  bool created = false;
  auto key = transport::load_key_file(options_.key_file, true, &created);
  if (auto* e = key.if_error()) return *e;
  if (created) log_info("created authentication key " + options_.key_file + " (mode 0600; copy it to other hosts' clients)");
  intake_->set_auth(std::make_unique<transport::MessageAuth>(*key));
  // The replay window is in memory: what was captured before this start must not pass it now.
  intake_->set_replay_window_start_ns(transport::realtime_ns());
  options_.transport.sign_key = *key;
  options_.transport.sign_ordered = false;  // clients check tags, not counter order
  return {};
}

}  // namespace tunesim::app
