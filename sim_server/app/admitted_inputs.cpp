// Server: the intake's outlet (what a checked INPUT / REQUEST / FRAME_REQUEST leads to) and the
// sim thread's side of admitted inputs: drained fairly each update, applied, acknowledged by tick.
#include <tunesim/reply_t.hpp>

#include "sim_server/app/log.hpp"
#include "sim_server/app/message_validation.hpp"
#include "sim_server/app/server.hpp"
#include "sim_server/transport/lcm_codec.hpp"

namespace tunesim::app {

void Server::init_intake() {
  Intake::Outlet out;
  out.reject_input = [this](const tunesim::input_t& in, const std::string& e) { publish_ack(in.client_id, in.seq, false, -1, e); };
  out.inputs_queued = [this] { post_drain(); };
  out.reply_error = [this](const tunesim::request_t& r, const std::string& e) { reply_error(r, e); };
  out.publish_reply = [this](const tunesim::reply_t& rep) { publish(channels::kReply, rep); };
  out.handle_request = [this](const tunesim::request_t& r) { handle_request(r); };
  out.handle_frame_request = [this](const tunesim::frame_request_t& r) { handle_frame_request(r); };
  out.command_queue_depth = [this] { return loop_->queue_depth(); };
  out.current_tick = [this] { return static_cast<int64_t>(status_.tick()); };
  intake_ = std::make_unique<Intake>(stats_, replies_, std::move(out));
}

void Server::post_drain() {
  // One drain command in the SimLoop queue at a time, whatever the number of inputs waiting.
  if (!drain_posted_.exchange(true)) loop_->post([this](SimLoop& loop) { drain_admitted_inputs(loop); });
}

void Server::drain_admitted_inputs(SimLoop& loop) {
  drain_posted_ = false;  // before taking: an input offered from here on posts a new drain
  admitted_.clear();
  const bool more = intake_->take_inputs(transport::monotonic_ns(), admitted_);
  for (const InputAdmission::Item& item : admitted_) apply_input(loop, item.input);
  admitted_.clear();
  if (more && !drain_posted_.exchange(true)) loop.post([this](SimLoop& l) { drain_admitted_inputs(l); });
}

void Server::apply_input(SimLoop& loop, const tunesim::input_t& in) {
  if (replay_mode_on_sim_thread() == 2) {  // the replay's recorded inputs drive every tick
    ++stats_.rejected;
    stats_.reasons.add("replaying.INPUT");
    publish_ack(in.client_id, in.seq, false, -1, kNotAppliedWhileReplaying);
    return;
  }
  TickInputs& live = loop.live_inputs();
  if (live.events.size() + in.events.size() > kMaxEventsPerTick) {  // held while paused; history keeps 255
    ++stats_.rejected;
    publish_ack(in.client_id, in.seq, false, -1,
                "input_t.events: " + std::to_string(live.events.size()) + " events already wait for the next tick; at most " +
                    std::to_string(kMaxEventsPerTick) + " per tick (step or play first)");
    return;
  }
  const int mask = static_cast<uint8_t>(in.value_mask);
  if (mask & tunesim::input_t::THROTTLE) live.values.throttle = in.throttle;
  if (mask & tunesim::input_t::BRAKE) live.values.brake = in.brake;
  if (mask & tunesim::input_t::STEER) live.values.steer = in.steer;
  if (mask & tunesim::input_t::HANDBRAKE) live.values.handbrake = in.handbrake;
  for (int8_t e : in.events) live.events.push_back(static_cast<InputEvent>(e));
  ++stats_.inputs_applied;
  when_applied(loop, [this, id = in.client_id, seq = in.seq](uint64_t tick) {
    publish_ack(id, seq, true, static_cast<int64_t>(tick), "");
  });
}

}  // namespace tunesim::app
