// Server: what happens to an input or request after it was decoded, validated and
// authenticated: fair, bounded admission (input_admission.hpp) and the hand-over to the sim thread.
#include <tunesim/reply_t.hpp>

#include "sim_server/app/log.hpp"
#include "sim_server/app/message_validation.hpp"
#include "sim_server/app/server.hpp"
#include "sim_server/transport/lcm_codec.hpp"

namespace tunesim::app {

namespace {
constexpr double kRequestRateHz = 200;      // per client: far above any tool's need
constexpr double kRequestBurst = 50;
constexpr double kBusyReplyRateHz = 20;     // busy answers per client, so a flood gets no reply flood
constexpr size_t kMaxQueuedCommands = 256;  // requests wait at most ~one update behind these
constexpr int64_t kMaxRequestAgeNs = 100'000'000;
}  // namespace

void Server::init_admission() {
  admission_ = std::make_unique<InputAdmission>(AdmissionLimits{}, stats_);
  const size_t clients = AdmissionLimits{}.max_clients;
  request_buckets_ = std::make_unique<ClientBuckets>(kRequestRateHz, kRequestBurst, clients);
  busy_reply_buckets_ = std::make_unique<ClientBuckets>(kBusyReplyRateHz, kBusyReplyRateHz, clients);
}

void Server::admit_input(tunesim::input_t&& in, int64_t receive_ns) {
  if (admission_->offer(std::move(in), receive_ns, transport::monotonic_ns()) != InputAdmission::Offer::Queued) return;
  // One drain command in the SimLoop queue at a time, whatever the number of inputs waiting.
  if (!drain_posted_.exchange(true)) loop_->post([this](SimLoop& loop) { drain_admitted_inputs(loop); });
}

void Server::drain_admitted_inputs(SimLoop& loop) {
  drain_posted_ = false;  // before taking: an input offered from here on posts a new drain
  admitted_.clear();
  const bool more = admission_->take(transport::monotonic_ns(), admitted_);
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

bool Server::admit_request(const transport::ReceivedMessage& m, const tunesim::request_t& r) {
  const int64_t now = transport::monotonic_ns();
  std::string why;
  if (now - m.receive_time_ns > kMaxRequestAgeNs) {
    stats_.drop("stale_request");
    why = "server busy: the request waited " + std::to_string((now - m.receive_time_ns) / 1000000) +
          " ms to be read (at most " + std::to_string(kMaxRequestAgeNs / 1000000) + " ms); retry";
  } else if (!request_buckets_->take(r.client_id, now)) {
    stats_.drop("rate_limited.REQUEST");
    why = "server busy: client '" + r.client_id + "' sent more than " + std::to_string(static_cast<int>(kRequestRateHz)) +
          " requests per second; retry later";
  } else if (loop_->queue_depth() > kMaxQueuedCommands) {
    stats_.drop("queue_full.REQUEST");
    why = "server busy: " + std::to_string(loop_->queue_depth()) + " commands wait for the sim thread (at most " +
          std::to_string(kMaxQueuedCommands) + "); retry";
  } else {
    return true;
  }
  if (busy_reply_buckets_->take(r.client_id, now)) reply_busy(r, why);
  return false;
}

void Server::reply_busy(const tunesim::request_t& r, const std::string& why) {
  // Not cached: a retry with the same request id is handled afresh once the server has room.
  tunesim::reply_t rep;
  rep.client_id = r.client_id;
  rep.request_id = r.request_id;
  rep.kind = r.kind;
  rep.ok = false;
  rep.error = why;
  rep.payload_json = "{}";
  rep.tick = static_cast<int64_t>(status_.tick());
  publish(channels::kReply, rep);
}

}  // namespace tunesim::app
