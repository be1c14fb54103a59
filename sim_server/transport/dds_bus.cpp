#include "sim_server/transport/dds_bus.hpp"

#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <pthread.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <map>

#include "sim_server/transport/dds_config.hpp"
#include "sim_server/transport/dds_sample_codec.hpp"
#include "sim_server/transport/dds_type_guard.h"
#include "sim_server/transport/rtps_source_block.hpp"
#include "sim_server/transport/udp_sockets.hpp"
#include "tunesim_envelope.h"

namespace tunesim::transport {

namespace {
// A full reader makes reliable writers wait (flow control), so the depth is also the queue a
// well-behaved client's sample waits behind during a flood: 65,536 gave acks p50 ~260 ms at
// 180k flood samples/s, 4,096 gives ~15 ms with no share lost; 256 throttles every writer
// into retransmit cycles (p50 ~35 ms). Measured with tunesim-server-bench flood --transport dds.
// (The daemon's control channels no longer queue here: kDdsControlReaderMaxSamples.)
constexpr int32_t kDdsReaderMaxSamples = 4096;
// Control channels' readers: samples wait here only until the control thread takes them; it
// takes one batch per reader, serves its queues, and takes again, so the history is a hand-over
// buffer. Measured (tunesim-server-bench flood --transport dds, load average 15-18): 1,024 and
// 4,096 gave the same acks; KEEP_LAST 1,024 (never refuses, so writers are never held back)
// lost 12-23 % of the well-behaved client's inputs, overwritten while the thread waited for a
// core. KEEP_ALL instead holds the writers back while the thread is behind.
constexpr int32_t kDdsControlReaderMaxSamples = 1024;
constexpr int kControlTakeBatch = 256;
constexpr int kControlServePerRound = 256;  // samples handed to handlers between takes

std::string dds_error(const char* what, dds_return_t rc) {
  return std::string("dds: ") + what + " failed: " + dds_strretcode(rc);
}

std::string write_error(const std::string& channel, dds_return_t rc) {
  // A timeout is a full history: at once, or after the channel's blocking time (make_qos).
  if (rc == DDS_RETCODE_TIMEOUT)
    return std::string(kDdsWriterFullError) + " on '" + channel +
           "': sample dropped (a reliable reader is not acknowledging)";
  return dds_error(("write on '" + channel + "'").c_str(), rc);
}

// blocking_ns: how long a reliable writer waits for a full history (dds_writer_max_blocking_ns).
dds_qos_t* make_qos(DdsQosClass c, int64_t blocking_ns = DDS_MSECS(50)) {
  dds_qos_t* q = dds_create_qos();
  switch (c) {
    case DdsQosClass::Reliable:
      // When a reliable reader stops acknowledging (slow, stopped, or gone until its lease ends)
      // and the writer's history is full, dds_write waits up to blocking_ns, then fails with
      // DDS_RETCODE_TIMEOUT and the sample is dropped (counted by the caller). The daemon's
      // channels use 0: a wait would stall the publishing thread (the sim thread publishes acks).
      dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, blocking_ns);
      dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
      dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
      break;
    case DdsQosClass::BestEffort:
      dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 32);
      dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
      break;
    case DdsQosClass::Latched:
      dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, blocking_ns);  // as above
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);  // per channel (the key)
      dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
      break;
  }
  return q;
}
}  // namespace

DdsBus::DdsBus(int domain_id, DdsControlOptions control) : domain_id_(domain_id), control_(std::move(control)) {}

Result<std::unique_ptr<DdsBus>> DdsBus::open(int domain_id, const std::string& interface_address,
                                             DdsControlOptions control) {
  if (domain_id < 0 || domain_id > kMaxDdsDomain) {
    const std::string range = "[0, " + std::to_string(kMaxDdsDomain) + "]";
    return Error{"dds: domain = " + std::to_string(domain_id) + " out of range " + range, "dds-domain",
                 std::to_string(domain_id), range};
  }
  std::unique_ptr<DdsBus> bus(new DdsBus(domain_id, std::move(control)));
  if (auto opened = bus->init(interface_address); !opened) return opened.error();
  return bus;
}

Result<void> DdsBus::init(const std::string& interface_address) {
  const int domain_id = domain_id_;
  if (!tunesim_dds_type_guard_active()) {
    // Without it any participant on the domain can crash this process (dds_type_guard.h).
    return error("dds: the guard against foreign type objects (dds_type_guard.c) does not interpose libddsc's "
                 "ddsi_xt_validate; link with tunesim_transport's export options");
  }
  // Cyclone's sockets are the UDP sockets that creating the domain and participant open.
  std::vector<UdpSocket> sockets_before;
  if (!control_.channels.empty()) sockets_before = this_process_udp_sockets();
  const char* uri = std::getenv("CYCLONEDDS_URI");
  if (uri == nullptr || *uri == '\0') {
    // Creating an existing domain (a second bus in this process) fails harmlessly.
    const std::string config =
        interface_address.empty() ? dds_loopback_config_xml() : dds_interface_config_xml(interface_address);
    const dds_entity_t dom = dds_create_domain(static_cast<dds_domainid_t>(domain_id), config.c_str());
    (void)dom;
  }
  participant_ = dds_create_participant(static_cast<dds_domainid_t>(domain_id), nullptr, nullptr);
  if (participant_ < 0) {
    const dds_return_t rc = participant_;
    participant_ = 0;
    return error(dds_error("create participant", rc));
  }
  if (!control_.channels.empty())
    for (const UdpSocket& u : udp_sockets_opened_since(sockets_before)) cyclone_fds_.push_back(u.fd);
  for (int i = 0; i < kDdsQosClassCount; ++i) {
    const auto c = static_cast<DdsQosClass>(i);
    dds_qos_t* q = make_qos(c);
    topics_[i] = dds_create_topic(participant_, &tunesim_dds_Envelope_desc, dds_topic_name(c), q, nullptr);
    if (topics_[i] < 0) {
      dds_delete_qos(q);
      return error(dds_error("create topic", topics_[i]));
    }
    dds_delete_qos(q);  // its writer comes with the first message that needs it
  }
  waitset_ = dds_create_waitset(participant_);
  guard_ = dds_create_guardcondition(participant_);
  if (waitset_ < 0 || guard_ < 0) return error("dds: cannot create waitset");
  dds_waitset_attach(waitset_, guard_, guard_);
  if (!control_.channels.empty()) {
    control_waitset_ = dds_create_waitset(participant_);
    control_guard_ = dds_create_guardcondition(participant_);
    if (control_waitset_ < 0 || control_guard_ < 0) return error("dds: cannot create the control waitset");
    dds_waitset_attach(control_waitset_, control_guard_, control_guard_);
  }
  return {};
}

DdsBus::~DdsBus() {
  stop();
  if (participant_ > 0) dds_delete(participant_);  // deletes every child entity
}

DdsBus::TypedChannel* DdsBus::typed_channel(const std::string& channel) {
  auto it = typed_.find(channel);
  if (it != typed_.end()) return it->second.topic > 0 ? &it->second : nullptr;
  TypedChannel& tc = typed_[channel];  // remembered even when refused, so it is tried once
  tc.type = dds_type_for_channel(channel);
  if (tc.type == nullptr || participant_ <= 0) return nullptr;
  dds_qos_t* q = make_qos(dds_qos_class_for_channel(channel));
  const dds_entity_t t = dds_create_topic(participant_, tc.type->descriptor, channel.c_str(), q, nullptr);
  dds_delete_qos(q);
  if (t < 0) return nullptr;
  tc.topic = t;
  return &tc;
}

Result<bool> DdsBus::publish_typed(const std::string& channel, const void* data, size_t size) {
  dds_entity_t writer = 0;
  const DdsType* type = nullptr;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    TypedChannel* tc = typed_channel(channel);
    if (tc == nullptr) return false;
    if (tc->writer == 0) {
      dds_qos_t* q = make_qos(dds_qos_class_for_channel(channel), dds_writer_max_blocking_ns(channel));
      tc->writer = dds_create_writer(participant_, tc->topic, q, nullptr);
      dds_delete_qos(q);
    }
    if (tc->writer < 0) return false;
    writer = tc->writer;
    type = tc->type;
  }
  void* sample = dds_alloc(type->sample_size);  // zeroed
  const bool well_formed = dds_sample_from_lcm(*type, static_cast<const uint8_t*>(data), size, sample).ok();
  const dds_return_t rc = well_formed ? dds_write(writer, sample) : DDS_RETCODE_OK;
  dds_free_sample_contents(*type, sample);
  dds_free(sample);
  if (rc != DDS_RETCODE_OK) return error(write_error(channel, rc));
  return well_formed;
}

Result<void> DdsBus::publish(std::string_view channel, const void* data, size_t size) {
  const int c = static_cast<int>(dds_qos_class_for_channel(channel));
  if (participant_ <= 0 || topics_[c] <= 0) return error("dds: not connected");
  if (size > 0xffffffffu) return error("dds: message too large");
  const std::string ch(channel);
  Result<bool> typed = publish_typed(ch, data, size);
  if (!typed) return typed.error();
  if (*typed) return {};
  // Not a well-formed message of the channel's type (or no type): the bytes as they are.
  dds_entity_t writer;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (writers_[c] == 0) {
      dds_qos_t* q = make_qos(static_cast<DdsQosClass>(c));
      writers_[c] = dds_create_writer(participant_, topics_[c], q, nullptr);
      dds_delete_qos(q);
    }
    writer = writers_[c];
  }
  if (writer < 0) return error(dds_error("create writer", writer));
  tunesim_dds_Envelope e{};
  e.channel = const_cast<char*>(ch.c_str());
  e.payload._maximum = static_cast<uint32_t>(size);
  e.payload._length = static_cast<uint32_t>(size);
  e.payload._buffer = static_cast<uint8_t*>(const_cast<void*>(data));
  e.payload._release = false;
  const dds_return_t rc = dds_write(writer, &e);
  if (rc != DDS_RETCODE_OK) return error(write_error(ch, rc));
  return {};
}

void DdsBus::ensure_reader(DdsQosClass c) {
  const int i = static_cast<int>(c);
  const bool control = c == DdsQosClass::Reliable && control_waitset_ > 0;
  if (readers_[i] > 0 || (control && control_envelope_reader_ > 0) || participant_ <= 0) return;
  dds_qos_t* q = make_qos(c);
  // KEEP_ALL readers hold at most this many samples not yet taken: memory stays bounded under
  // a flood (reliable writers then wait, at most their blocking time, instead of growing it).
  if (c == DdsQosClass::Reliable)
    dds_qset_resource_limits(q, control ? kDdsControlReaderMaxSamples : kDdsReaderMaxSamples, DDS_LENGTH_UNLIMITED,
                             DDS_LENGTH_UNLIMITED);
  const dds_entity_t r = dds_create_reader(participant_, topics_[i], q, nullptr);
  dds_delete_qos(q);
  if (r < 0) return;
  dds_set_status_mask(r, DDS_DATA_AVAILABLE_STATUS);
  if (control) {
    control_envelope_reader_ = r;
    dds_waitset_attach(control_waitset_, r, r);
    return;
  }
  readers_[i] = r;
  dds_waitset_attach(waitset_, r, r);
}

void DdsBus::ensure_typed_reader(const std::string& channel) {
  TypedChannel* tc = typed_channel(channel);
  if (tc == nullptr || tc->reader != 0) return;
  const DdsQosClass c = dds_qos_class_for_channel(channel);
  const auto ctl = std::find(control_.channels.begin(), control_.channels.end(), channel);
  const bool control = ctl != control_.channels.end() && c == DdsQosClass::Reliable && control_waitset_ > 0;
  dds_qos_t* q = make_qos(c);
  if (c == DdsQosClass::Reliable)
    dds_qset_resource_limits(q, control ? kDdsControlReaderMaxSamples : kDdsReaderMaxSamples, DDS_LENGTH_UNLIMITED,
                             DDS_LENGTH_UNLIMITED);
  const dds_entity_t r = dds_create_reader(participant_, tc->topic, q, nullptr);
  dds_delete_qos(q);
  tc->reader = r < 0 ? -1 : r;
  if (r < 0) return;
  dds_set_status_mask(r, DDS_DATA_AVAILABLE_STATUS);
  if (control) {
    tc->control = static_cast<int>(ctl - control_.channels.begin());
    control_readers_.emplace_back(tc->control, r);
    dds_waitset_attach(control_waitset_, r, r);
  } else {
    dds_waitset_attach(waitset_, r, r);
  }
}

void DdsBus::ensure_discovery_reader() {
  if (discovery_reader_ != 0 || participant_ <= 0) return;
  const dds_entity_t r = dds_create_reader(participant_, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr);
  discovery_reader_ = r < 0 ? -1 : r;
  if (r < 0) return;
  dds_set_status_mask(r, DDS_DATA_AVAILABLE_STATUS);
  dds_waitset_attach(waitset_, r, r);
}

SubscriptionId DdsBus::add(std::unique_ptr<Subscription> sub, int qos_mask) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (participant_ <= 0) return -1;
  for (int i = 0; i < kDdsQosClassCount; ++i)
    if (qos_mask & (1 << i)) ensure_reader(static_cast<DdsQosClass>(i));
  const SubscriptionId id = next_id_++;
  subs_[id] = std::move(sub);
  ++generation_;
  return id;
}

SubscriptionId DdsBus::subscribe(const std::string& channel, Handler handler) {
  auto sub = std::make_unique<Subscription>();
  sub->handler = std::move(handler);
  sub->exact = true;
  sub->channel = channel;
  const SubscriptionId id = add(std::move(sub), 1 << static_cast<int>(dds_qos_class_for_channel(channel)));
  if (id >= 0) {
    std::lock_guard<std::mutex> lock(mutex_);
    ensure_typed_reader(channel);
  }
  return id;
}

SubscriptionId DdsBus::subscribe_pattern(const std::string& pattern, Handler handler) {
  auto sub = std::make_unique<Subscription>();
  sub->handler = std::move(handler);
  sub->exact = false;
  try {
    sub->pattern = std::regex(pattern);
  } catch (const std::regex_error&) {
    return -1;
  }
  const std::regex pattern_copy = sub->pattern;
  const SubscriptionId id = add(std::move(sub), (1 << kDdsQosClassCount) - 1);
  if (id >= 0) {
    std::lock_guard<std::mutex> lock(mutex_);
    ensure_discovery_reader();
    for (const auto& [topic, type_name] : discovered_)  // typed topics discovered before
      if (const DdsType* t = dds_type_for_channel(topic);
          t && type_name == t->dds_name && std::regex_match(topic, pattern_copy))
        ensure_typed_reader(topic);
  }
  return id;
}

void DdsBus::unsubscribe(SubscriptionId id) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = subs_.find(id);
  if (it == subs_.end()) return;
  it->second->active = false;
  ++generation_;
}

Result<void> DdsBus::start() {
  if (participant_ <= 0) return error("dds: not connected");
  if (thread_.joinable()) return {};
  stop_ = false;
  dds_set_guardcondition(guard_, false);
  thread_ = std::thread([this] { run(); });
  if (control_waitset_ > 0) {
    dds_set_guardcondition(control_guard_, false);
    control_thread_ = std::thread([this] { run_control(); });
  }
  return {};
}

void DdsBus::stop() {
  stop_ = true;
  if (guard_ > 0) dds_set_guardcondition(guard_, true);
  if (control_guard_ > 0) dds_set_guardcondition(control_guard_, true);
  if (thread_.joinable()) thread_.join();
  if (control_thread_.joinable()) control_thread_.join();
}

void DdsBus::dispatch(const char* channel, const uint8_t* data, size_t size, int64_t receive_time_ns) {
  std::vector<Subscription*> targets;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    auto& entry = match_cache_[channel];
    if (entry.first != generation_ + 1) {  // +1 so a fresh entry (0) is never taken as valid
      entry.second.clear();
      for (auto& [id, sub] : subs_) {
        if (!sub->active) continue;
        const bool match = sub->exact ? sub->channel == channel : std::regex_match(channel, sub->pattern);
        if (match) entry.second.push_back(sub.get());
      }
      entry.first = generation_ + 1;
    }
    targets = entry.second;
  }
  ReceivedMessage m;
  m.channel = channel;
  m.data = data;
  m.size = size;
  m.receive_time_ns = receive_time_ns != 0 ? receive_time_ns : monotonic_ns();
  for (Subscription* s : targets)
    if (s->active) s->handler(m);
}

// New publications in the domain: a typed topic whose name an active pattern subscription
// matches (and whose type is the channel's) gets a reader.
void DdsBus::take_discovered() {
  constexpr int kBatch = 16;
  for (;;) {
    void* samples[kBatch] = {nullptr};
    dds_sample_info_t infos[kBatch];
    const int n = dds_take(discovery_reader_, samples, infos, kBatch, kBatch);
    if (n <= 0) break;
    std::lock_guard<std::mutex> lock(mutex_);
    for (int k = 0; k < n; ++k) {
      if (!infos[k].valid_data) continue;
      const auto* ep = static_cast<const dds_builtintopic_endpoint_t*>(samples[k]);
      if (ep->topic_name == nullptr || ep->type_name == nullptr) continue;
      const std::string topic = ep->topic_name;
      const DdsType* t = dds_type_for_channel(topic);
      if (t == nullptr || std::string(ep->type_name) != t->dds_name) continue;
      // Bounded: a participant announcing endless topic names gets no more readers here.
      if (discovered_.size() >= 4096 && !discovered_.count(topic)) continue;
      discovered_[topic] = ep->type_name;
      for (auto& [id, sub] : subs_)
        if (sub->active && !sub->exact && std::regex_match(topic, sub->pattern)) {
          ensure_typed_reader(topic);
          break;
        }
    }
    dds_return_loan(discovery_reader_, samples, n);
    if (n < kBatch) break;
  }
}

void DdsBus::take_typed(const std::string& channel, int32_t reader) {
  constexpr int kBatch = 64;
  const DdsType* type = dds_type_for_channel(channel);
  for (;;) {
    void* samples[kBatch] = {nullptr};
    dds_sample_info_t infos[kBatch];
    const int n = dds_take(reader, samples, infos, kBatch, kBatch);
    if (n <= 0) break;
    for (int k = 0; k < n; ++k) {
      if (!infos[k].valid_data) continue;
      dds_sample_to_lcm(*type, samples[k], &rx_bytes_);
      dispatch(channel.c_str(), rx_bytes_.data(), rx_bytes_.size());
    }
    dds_return_loan(reader, samples, n);
    if (n < kBatch) break;
  }
}

void DdsBus::run() {
  constexpr int kBatch = 64;
  std::vector<std::pair<std::string, dds_entity_t>> typed_readers;
  while (!stop_.load()) {
    dds_waitset_wait(waitset_, nullptr, 0, DDS_MSECS(100));
    if (stop_.load()) break;
    dds_entity_t discovery;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      discovery = discovery_reader_;
    }
    if (discovery > 0) take_discovered();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      typed_readers.clear();
      for (const auto& [ch, tc] : typed_)
        if (tc.reader > 0 && tc.control < 0) typed_readers.emplace_back(ch, tc.reader);
    }
    for (const auto& [ch, r] : typed_readers) take_typed(ch, r);
    for (int i = 0; i < kDdsQosClassCount; ++i) {
      dds_entity_t r;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        r = readers_[i];
      }
      if (r <= 0) continue;
      for (;;) {
        void* samples[kBatch] = {nullptr};
        dds_sample_info_t infos[kBatch];
        const int n = dds_take(r, samples, infos, kBatch, kBatch);
        if (n <= 0) break;
        for (int k = 0; k < n; ++k) {
          if (!infos[k].valid_data) continue;
          const auto* e = static_cast<const tunesim_dds_Envelope*>(samples[k]);
          dispatch(e->channel ? e->channel : "", e->payload._buffer, e->payload._length);
        }
        dds_return_loan(r, samples, n);
        if (n < kBatch) break;
      }
    }
  }
}

// The control channels' samples: taken as they arrive (a batch per reader), each writer's
// bucket consulted by its publication handle before the sample is re-encoded, then the
// writers' queues served in turn (at most kControlServePerRound before the next take).
void DdsBus::run_control() {
  pthread_setname_np(pthread_self(), "dds-control");  // for per-thread CPU figures (benches)
  DdsWriterQueues queues(control_.limits);
  const size_t nch = control_.channels.size();
  std::vector<const DdsType*> types;
  std::vector<std::string> rate_limited_reason, queue_full_reason;
  for (const auto& c : control_.channels) {
    types.push_back(dds_type_for_channel(c));
    const size_t slash = c.rfind('/');
    const std::string suffix = slash == std::string::npos ? c : c.substr(slash + 1);
    rate_limited_reason.push_back("source_rate_limited." + suffix);
    queue_full_reason.push_back("source_queue_full." + suffix);
  }
  // Index nch: the envelope topic (tunesim_raw_reliable), whatever channel its samples name.
  rate_limited_reason.push_back("source_rate_limited.raw");
  queue_full_reason.push_back("source_queue_full.raw");
  std::vector<int64_t> rate_limited(nch + 1, 0), queue_full(nch + 1, 0);
  std::vector<std::pair<int, dds_entity_t>> readers;
  ddsi_serdata* serdata[kControlTakeBatch];
  dds_sample_info_t infos[kControlTakeBatch];
  bool more = false;  // a take came back full: samples wait (a take clears DATA_AVAILABLE)
  std::map<GuidPrefix, int64_t> blocked;  // participant -> CLOCK_MONOTONIC end of its block
  std::map<uint64_t, GuidPrefix> participant_of;  // publication handle -> its participant
  auto refilter = [&] {  // false: the filter could not be attached (the bucket is then the only limit)
    std::vector<GuidPrefix> list;
    for (const auto& [p, until] : blocked) list.push_back(p);
    return attach_rtps_block(cyclone_fds_, list).ok();
  };
  auto block_writer = [&](dds_entity_t reader, uint64_t handle, int64_t now) {
    if (control_.block_s <= 0 || cyclone_fds_.empty() || blocked.size() >= kMaxBlockedParticipants) return;
    auto it = participant_of.find(handle);
    if (it == participant_of.end()) {
      dds_builtintopic_endpoint_t* ep = dds_get_matched_publication_data(reader, handle);
      if (ep == nullptr) return;
      GuidPrefix p{};
      std::memcpy(p.data(), ep->participant_key.v, p.size());
      dds_builtintopic_free_endpoint(ep);
      if (participant_of.size() >= 1024) participant_of.clear();
      it = participant_of.emplace(handle, p).first;
    }
    if (!blocked.emplace(it->second, now + static_cast<int64_t>(control_.block_s * 1e9)).second) return;
    if (refilter()) participants_blocked_.fetch_add(1, std::memory_order_relaxed);
  };
  while (!stop_.load()) {
    const int64_t idle_ns = blocked.empty() ? DDS_MSECS(100) : DDS_MSECS(10);  // blocks end on time
    dds_waitset_wait(control_waitset_, nullptr, 0, queues.queued() > 0 || more ? 0 : idle_ns);
    if (stop_.load()) break;
    more = false;
    if (!blocked.empty()) {
      const int64_t t = monotonic_ns();
      const size_t before = blocked.size();
      for (auto it = blocked.begin(); it != blocked.end();) it = it->second <= t ? blocked.erase(it) : std::next(it);
      if (blocked.size() != before) (void)refilter();
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      readers = control_readers_;
      if (control_envelope_reader_ > 0) readers.emplace_back(static_cast<int>(nch), control_envelope_reader_);
    }
    for (const auto& [ch, r] : readers) {
      // Serialized (dds_takecdr): a refused sample is never deserialized.
      const int n = dds_takecdr(r, serdata, kControlTakeBatch, infos, 0);
      if (n <= 0) continue;
      const int64_t now = monotonic_ns();
      const bool behind = n == kControlTakeBatch;
      for (int k = 0; k < n; ++k) {
        if (!infos[k].valid_data) continue;
        const auto verdict = queues.admit(infos[k].publication_handle, now, behind);
        if (verdict != DdsWriterQueues::Verdict::Admit) {
          ++rate_limited[static_cast<size_t>(ch)];
          if (verdict == DdsWriterQueues::Verdict::RateLimited) block_writer(r, infos[k].publication_handle, now);
          continue;
        }
        DdsWriterQueues::Item item;
        item.channel = ch;
        item.receive_time_ns = now;
        if (static_cast<size_t>(ch) < nch) {
          const DdsType& type = *types[static_cast<size_t>(ch)];
          void* sample = dds_alloc(type.sample_size);  // zeroed
          const bool ok = ddsi_serdata_to_sample(serdata[k], sample, nullptr, nullptr);
          if (ok) dds_sample_to_lcm(type, sample, &item.bytes);
          dds_sample_free(sample, type.descriptor, DDS_FREE_ALL);
          if (!ok) continue;
        } else {
          tunesim_dds_Envelope e{};
          const bool ok = ddsi_serdata_to_sample(serdata[k], &e, nullptr, nullptr);
          if (ok) {
            item.channel_name = e.channel ? e.channel : "";
            item.bytes.assign(e.payload._buffer, e.payload._buffer + e.payload._length);
          }
          dds_sample_free(&e, &tunesim_dds_Envelope_desc, DDS_FREE_CONTENTS);
          if (!ok) continue;
        }
        if (queues.push(infos[k].publication_handle, std::move(item))) ++queue_full[static_cast<size_t>(ch)];
      }
      for (int k = 0; k < n; ++k) ddsi_serdata_unref(serdata[k]);
      more = more || behind;
    }
    DdsWriterQueues::Item item;
    for (int k = 0; k < kControlServePerRound && queues.pop(&item); ++k)
      dispatch(static_cast<size_t>(item.channel) < nch ? control_.channels[static_cast<size_t>(item.channel)].c_str()
                                                       : item.channel_name.c_str(),
               item.bytes.data(), item.bytes.size(), item.receive_time_ns);
    if (!control_.on_drop) continue;
    for (size_t c = 0; c <= nch; ++c) {
      if (rate_limited[c] > 0) control_.on_drop(rate_limited_reason[c], rate_limited[c]);
      if (queue_full[c] > 0) control_.on_drop(queue_full_reason[c], queue_full[c]);
      rate_limited[c] = queue_full[c] = 0;
    }
  }
}

}  // namespace tunesim::transport
