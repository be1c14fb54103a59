// tunesim-server-bench: end-to-end figures of the daemon on loopback (issue 3, section 7).
//   ack:      publish INPUT -> INPUT_ACK received, p50 / p99 / max over N inputs sent at a fixed
//             rate to a real-time 1 kHz server.
//   lateness: tick lateness p50 / p99 (from STATUS, per 1 s window) and achieved tick rate
//             (ticks seen in STATE over the wall time) with STATE published every tick.
//   flood:    4 publishers (processes: tunesim-test-flooder) send INPUT as fast as they can for
//             --flood-seconds while a fifth, well-behaved client (this program) sends at 100 Hz:
//             its ack p50 / p99 (and where the time goes) and share acknowledged, the
//             tick rate, flood inputs applied more than 100 ms after the flood ended, the
//             server's RSS before / after, and STATUS's drops by reason (issue 8).
// Starts build/bin/tunesim-server itself on its own LCM port / DDS domain. Prints figures
// (--json for one JSON object); never asserts. Exit status 0, or 1 when the server failed.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>
#include <vector>

#include <tunesim/input_ack_t.hpp>
#include <tunesim/input_t.hpp>
#include <tunesim/reply_t.hpp>
#include <tunesim/request_t.hpp>
#include <tunesim/state_t.hpp>
#include <tunesim/status_t.hpp>

#include "msgs/channels.hpp"
#include "bench/bench_key.hpp"
#include "bench/proc_threads.hpp"
#include "sim_server/transport/bus_factory.hpp"
#include "sim_server/transport/lcm_bus.hpp"
#include "sim_server/transport/lcm_codec.hpp"
#include "tests/support/child_process.hpp"

using namespace tunesim;
using namespace std::chrono_literals;

namespace {

struct Settings {
  std::string transport = "both";
  int lcm_port = 7790;
  int dds_domain = 28;
  int inputs = 10000;
  double input_rate_hz = 1000;
  double seconds = 60;
  bool json = false;
  std::string server;
  int server_nice = 0;
  int server_rt_priority = 0;
  double flood_seconds = 10;
  int flooders = 4;
  double good_rate_hz = 100;
  int server_recv_buf_bytes = 0;  // 0: the default URL's recv_buf_size
  int client_recv_buf_bytes = 0;
};

// The bench's LCM URL on its port; recv_buf_bytes > 0 replaces the default socket buffer size.
std::string lcm_url(const Settings& s, int recv_buf_bytes) {
  const std::string url = transport::lcm_url_for_port(s.lcm_port);
  if (recv_buf_bytes <= 0) return url;
  return url.substr(0, url.find("recv_buf_size=")) + "recv_buf_size=" + std::to_string(recv_buf_bytes);
}

std::string self_dir() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return ".";
  std::string p(buf, static_cast<size_t>(n));
  return p.substr(0, p.rfind('/'));
}

transport::TransportOptions transport_options(const Settings& s, const std::string& kind) {
  transport::TransportOptions o;
  o.transport = kind;
  o.lcm_url = lcm_url(s, s.client_recv_buf_bytes);
  o.dds_domain = s.dds_domain;
  o.sign_key = bench::load_bench_key(bench::bench_key_file());
  return o;
}

class Child {
 public:
  Child(const Settings& s, const std::string& kind, std::vector<std::string> extra) {
    std::vector<std::string> args = {s.server, "--transport", kind, "--render", "false", "--log-level", "warn",
                                     "--key-file", bench::bench_key_file()};
    if (kind == "lcm") {
      args.push_back("--lcm-url");
      args.push_back(lcm_url(s, s.server_recv_buf_bytes));
    } else {
      args.push_back("--dds-domain");
      args.push_back(std::to_string(s.dds_domain));
    }
    for (auto& a : extra) args.push_back(a);
    if (s.server_nice != 0) {
      args.push_back("--nice");
      args.push_back(std::to_string(s.server_nice));
    }
    if (s.server_rt_priority != 0) {
      args.push_back("--rt-priority");
      args.push_back(std::to_string(s.server_rt_priority));
    }
    std::string error;
    if (!child_.start(args, test::SpawnOptions{}, &error)) std::fprintf(stderr, "tunesim-server-bench: %s\n", error.c_str());
  }
  ~Child() { child_.stop(std::chrono::seconds(30)); }  // SIGTERM; SIGKILL if it hangs

 private:
  test::ChildProcess child_;

 public:
  pid_t pid() const { return child_.pid(); }
};

// VmRSS of pid in MiB from /proc/PID/status, or -1.
double rss_mib(pid_t pid) {
  FILE* f = std::fopen(("/proc/" + std::to_string(pid) + "/status").c_str(), "r");
  if (!f) return -1;
  char line[256];
  double kb = -1;
  while (std::fgets(line, sizeof line, f))
    if (std::sscanf(line, "VmRSS: %lf kB", &kb) == 1) break;
  std::fclose(f);
  return kb < 0 ? -1 : kb / 1024.0;
}

struct Percentiles {
  double p50 = 0, p99 = 0, max = 0;
};
Percentiles percentiles(std::vector<double> v) {
  Percentiles p;
  if (v.empty()) return p;
  std::sort(v.begin(), v.end());
  auto at = [&](double q) { return v[std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())))]; };
  p.p50 = at(0.5);
  p.p99 = at(0.99);
  p.max = v.back();
  return p;
}

// Waits for the server's reply to GET_STATUS (retrying), so discovery is done.
bool wait_ready(transport::Bus& bus, const std::string& client_id) {
  std::mutex m;
  std::condition_variable cv;
  bool got = false;
  const int sub = bus.subscribe(channels::name(channels::kDefaultInstance, channels::kReply), [&](const transport::ReceivedMessage& msg) {
    tunesim::reply_t r;
    if (transport::decode_message(msg, r) && r.client_id == client_id) {
      std::lock_guard<std::mutex> lock(m);
      got = true;
      cv.notify_all();
    }
  });
  tunesim::request_t req{};
  req.client_id = client_id;
  req.request_id = 1;
  req.kind = tunesim::request_t::GET_STATUS;
  const auto deadline = std::chrono::steady_clock::now() + 15s;
  bool ok = false;
  while (std::chrono::steady_clock::now() < deadline) {
    (void)transport::publish_message(bus, channels::name(channels::kDefaultInstance, channels::kRequest), req);
    std::unique_lock<std::mutex> lock(m);
    if (cv.wait_for(lock, 200ms, [&] { return got; })) {
      ok = true;
      break;
    }
  }
  bus.unsubscribe(sub);
  return ok;
}

nlohmann::ordered_json bench_ack(const Settings& s, const std::string& kind) {
  nlohmann::ordered_json out;
  out["transport"] = kind;
  Child server(s, kind, {"--mode", "realtime"});
  auto made = transport::make_bus(transport_options(s, kind));
  if (auto* e = made.if_error()) {
    out["error"] = e->message;
    return out;
  }
  std::unique_ptr<transport::Bus> bus = std::move(*made);
  const std::string id = "bench-ack-" + std::to_string(getpid());
  std::mutex m;
  std::vector<int64_t> sent_ns(static_cast<size_t>(s.inputs), 0);
  std::vector<double> latency_ms;
  latency_ms.reserve(static_cast<size_t>(s.inputs));
  int64_t rejected = 0;
  std::atomic<int64_t> acked{0};
  bus->subscribe(channels::name(channels::kDefaultInstance, channels::kInputAck), [&](const transport::ReceivedMessage& msg) {
    tunesim::input_ack_t a;
    if (!transport::decode_message(msg, a) || a.client_id != id) return;
    if (a.seq < 0 || a.seq >= s.inputs) return;
    std::lock_guard<std::mutex> lock(m);
    const int64_t t0 = sent_ns[static_cast<size_t>(a.seq)];
    if (t0 == 0) return;
    if (!a.ok) ++rejected;
    latency_ms.push_back(static_cast<double>(msg.receive_time_ns - t0) / 1e6);
    ++acked;
  });
  (void)bus->start();
  if (!wait_ready(*bus, id)) {
    out["error"] = "server did not answer";
    return out;
  }
  std::this_thread::sleep_for(300ms);
  const int64_t period_ns = static_cast<int64_t>(1e9 / s.input_rate_hz);
  int64_t next = transport::monotonic_ns();
  for (int i = 0; i < s.inputs; ++i) {
    while (transport::monotonic_ns() < next) std::this_thread::sleep_for(50us);
    next += period_ns;
    tunesim::input_t in{};
    in.client_id = id;
    in.seq = i;
    in.value_mask = tunesim::input_t::THROTTLE | tunesim::input_t::STEER;
    in.throttle = 0.3 + 0.2 * ((i / 500) % 2);
    in.steer = 0.1 * ((i / 250) % 3 - 1);
    const auto bytes = transport::encode_message(in);
    {
      std::lock_guard<std::mutex> lock(m);
      sent_ns[static_cast<size_t>(i)] = transport::monotonic_ns();
    }
    (void)bus->publish(channels::name(channels::kDefaultInstance, channels::kInput), bytes.data(), bytes.size());
  }
  std::this_thread::sleep_for(500ms);
  bus->stop();
  std::lock_guard<std::mutex> lock(m);
  const Percentiles p = percentiles(latency_ms);
  out["inputs"] = s.inputs;
  out["input_rate_hz"] = s.input_rate_hz;
  out["acks"] = acked.load();
  out["lost"] = s.inputs - acked.load();
  out["rejected"] = rejected;
  out["ack_latency_p50_ms"] = p.p50;
  out["ack_latency_p99_ms"] = p.p99;
  out["ack_latency_max_ms"] = p.max;
  return out;
}

nlohmann::ordered_json bench_lateness(const Settings& s, const std::string& kind) {
  nlohmann::ordered_json out;
  out["transport"] = kind;
  Child server(s, kind, {"--mode", "realtime", "--state-rate-hz", "1000"});
  auto made = transport::make_bus(transport_options(s, kind));
  if (auto* e = made.if_error()) {
    out["error"] = e->message;
    return out;
  }
  std::unique_ptr<transport::Bus> bus = std::move(*made);
  std::mutex m;
  bool measuring = false;
  int64_t first_tick = -1, last_tick = -1, first_ns = 0, last_ns = 0, states = 0;
  std::vector<double> p50s, p99s, maxes, rates;
  int64_t samples_first = -1, samples_last = 0, late_first = 0, late_last = 0;  // STATUS totals
  bus->subscribe(channels::name(channels::kDefaultInstance, channels::kState), [&](const transport::ReceivedMessage& msg) {
    tunesim::state_t st;
    if (!transport::decode_message(msg, st)) return;
    std::lock_guard<std::mutex> lock(m);
    if (!measuring) return;
    if (first_tick < 0) {
      first_tick = st.tick;
      first_ns = msg.receive_time_ns;
    }
    last_tick = st.tick;
    last_ns = msg.receive_time_ns;
    ++states;
  });
  bus->subscribe(channels::name(channels::kDefaultInstance, channels::kStatus), [&](const transport::ReceivedMessage& msg) {
    tunesim::status_t st;
    if (!transport::decode_message(msg, st)) return;
    std::lock_guard<std::mutex> lock(m);
    if (!measuring) return;
    p50s.push_back(st.tick_lateness_p50_ms);
    p99s.push_back(st.tick_lateness_p99_ms);
    maxes.push_back(st.tick_lateness_max_ms);
    rates.push_back(st.achieved_tick_rate_hz);
    if (samples_first < 0) {
      samples_first = st.tick_lateness_samples;
      late_first = st.tick_lateness_over_0_5ms;
    }
    samples_last = st.tick_lateness_samples;
    late_last = st.tick_lateness_over_0_5ms;
  });
  (void)bus->start();
  const std::string id = "bench-lateness-" + std::to_string(getpid());
  if (!wait_ready(*bus, id)) {
    out["error"] = "server did not answer";
    return out;
  }
  std::this_thread::sleep_for(1500ms);  // skip the first STATUS window (start-up)
  {
    std::lock_guard<std::mutex> lock(m);
    measuring = true;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(static_cast<int64_t>(s.seconds * 1000)));
  bus->stop();
  std::lock_guard<std::mutex> lock(m);
  const double wall_s = static_cast<double>(last_ns - first_ns) / 1e9;
  const double ticks = static_cast<double>(last_tick - first_tick);
  const double rate = wall_s > 0 ? ticks / wall_s : 0;
  out["seconds"] = wall_s;
  out["nominal_rate_hz"] = 1000.0;
  out["achieved_rate_hz"] = rate;
  out["rate_error_percent"] = (rate - 1000.0) / 10.0;
  out["states_received"] = states;
  out["states_lost"] = static_cast<int64_t>(ticks) + 1 - states;
  out["status_windows"] = p99s.size();
  out["lateness_p50_ms_median_window"] = percentiles(p50s).p50;
  out["lateness_p99_ms_median_window"] = percentiles(p99s).p50;
  out["lateness_p99_ms_worst_window"] = percentiles(p99s).max;
  out["lateness_max_ms"] = percentiles(maxes).max;
  // Over the whole run: p99 < 0.5 ms exactly when fewer than 1% of the ticks were later than that.
  const int64_t run_samples = samples_last - std::max<int64_t>(samples_first, 0);
  const double late_fraction = run_samples > 0 ? static_cast<double>(late_last - late_first) / run_samples : 0;
  out["lateness_run_samples"] = run_samples;
  out["lateness_run_fraction_over_0_5ms"] = late_fraction;
  out["lateness_run_p99_below_0_5ms"] = run_samples > 0 && late_fraction < 0.01;
  out["status_rate_hz_min"] = rates.empty() ? 0 : *std::min_element(rates.begin(), rates.end());
  return out;
}

nlohmann::ordered_json bench_flood(const Settings& s, const std::string& kind) {
  nlohmann::ordered_json out;
  out["transport"] = kind;
  Child server(s, kind, {"--mode", "realtime"});
  auto made = transport::make_bus(transport_options(s, kind));
  if (auto* e = made.if_error()) {
    out["error"] = e->message;
    return out;
  }
  std::unique_ptr<transport::Bus> bus = std::move(*made);
  const std::string id = "bench-good-" + std::to_string(getpid());
  const std::string flood_prefix = "bench-flood-" + std::to_string(getpid()) + "-";
  const int max_good = 100000;
  std::mutex m;
  std::vector<int64_t> sent_ns(max_good, 0), acked_ns(max_good, 0), applied_tick(max_good, -1);
  int64_t flood_start_ns = 0, flood_end_ns = 0;
  int64_t flood_acks = 0, flood_acks_late = 0, last_flood_ack_ns = 0;
  std::vector<std::pair<int64_t, int64_t>> states;  // (receive ns, tick)
  tunesim::status_t last_status{};
  int64_t last_status_ns = 0;
  bus->subscribe(channels::name(channels::kDefaultInstance, channels::kInputAck), [&](const transport::ReceivedMessage& msg) {
    tunesim::input_ack_t a;
    if (!transport::decode_message(msg, a)) return;
    std::lock_guard<std::mutex> lock(m);
    if (a.client_id == id) {
      if (a.ok && a.seq >= 0 && a.seq < max_good && acked_ns[static_cast<size_t>(a.seq)] == 0) {
        acked_ns[static_cast<size_t>(a.seq)] = msg.receive_time_ns;
        applied_tick[static_cast<size_t>(a.seq)] = a.applied_tick;
      }
    } else if (a.ok && a.client_id.rfind(flood_prefix, 0) == 0) {
      ++flood_acks;
      last_flood_ack_ns = std::max(last_flood_ack_ns, msg.receive_time_ns);
      // Applied more than 100 ms after the flood ended: it had waited more than 100 ms.
      if (flood_end_ns > 0 && msg.receive_time_ns > flood_end_ns + 100'000'000) ++flood_acks_late;
    }
  });
  bus->subscribe(channels::name(channels::kDefaultInstance, channels::kState), [&](const transport::ReceivedMessage& msg) {
    tunesim::state_t st;
    if (!transport::decode_message(msg, st)) return;
    std::lock_guard<std::mutex> lock(m);
    states.emplace_back(msg.receive_time_ns, st.tick);
  });
  bus->subscribe(channels::name(channels::kDefaultInstance, channels::kStatus), [&](const transport::ReceivedMessage& msg) {
    tunesim::status_t st;
    if (!transport::decode_message(msg, st)) return;
    std::lock_guard<std::mutex> lock(m);
    last_status = st;
    last_status_ns = msg.receive_time_ns;
  });
  (void)bus->start();
  if (!wait_ready(*bus, id)) {
    out["error"] = "server did not answer";
    return out;
  }
  std::this_thread::sleep_for(1500ms);
  auto status_after = [&](int64_t t_ns) {  // the first STATUS received after t_ns
    for (int i = 0; i < 300; ++i) {
      {
        std::lock_guard<std::mutex> lock(m);
        if (last_status_ns > t_ns) return last_status;
      }
      std::this_thread::sleep_for(10ms);
    }
    std::lock_guard<std::mutex> lock(m);
    return last_status;
  };
  const tunesim::status_t before = status_after(transport::monotonic_ns());
  const double rss_before = rss_mib(server.pid());

  // The well-behaved client: 100 Hz from 1 s before the flood to 1 s after it.
  std::atomic<bool> good_stop{false};
  std::atomic<int> good_sent{0};
  std::thread good([&] {
    const int64_t period = static_cast<int64_t>(1e9 / s.good_rate_hz);
    int64_t next = transport::monotonic_ns();
    for (int i = 0; i < max_good && !good_stop; ++i) {
      while (transport::monotonic_ns() < next) std::this_thread::sleep_for(200us);
      next += period;
      tunesim::input_t in{};
      in.client_id = id;
      in.seq = i;
      in.value_mask = tunesim::input_t::THROTTLE;
      in.throttle = 0.2;
      const auto bytes = transport::encode_message(in);
      {
        std::lock_guard<std::mutex> lock(m);
        sent_ns[static_cast<size_t>(i)] = transport::monotonic_ns();
      }
      (void)bus->publish(channels::name(channels::kDefaultInstance, channels::kInput), bytes.data(), bytes.size());
      good_sent = i + 1;
    }
  });
  std::this_thread::sleep_for(1000ms);

  // The flood: each publisher a process of its own (tunesim-test-flooder, next to this program),
  // as a hostile client is, as fast as it can for flood_seconds.
  std::vector<std::thread> flooders;
  std::vector<int64_t> flood_sent(static_cast<size_t>(s.flooders), 0), flood_refused(flood_sent);
  std::vector<std::string> flooder_errors(static_cast<size_t>(s.flooders));
  {
    std::lock_guard<std::mutex> lock(m);
    flood_start_ns = transport::monotonic_ns();
  }
  const auto threads_at_start = bench::sample_threads(server.pid());
  for (int k = 0; k < s.flooders; ++k) {
    flooders.emplace_back([&, k] {
      const auto u = static_cast<size_t>(k);
      const test::ProcessResult r = test::run_process(
          {self_dir() + "/tunesim-test-flooder", kind,
           kind == "lcm" ? lcm_url(s, s.client_recv_buf_bytes) : std::to_string(s.dds_domain), bench::bench_key_file(),
           channels::name(channels::kDefaultInstance, channels::kInput), flood_prefix + std::to_string(k),
           std::to_string(s.flood_seconds)},
          s.flood_seconds + 60);
      long long sent = 0, refused = 0;
      if (!r.ok() || std::sscanf(r.out.c_str(), "sent %lld failed %lld", &sent, &refused) != 2)
        flooder_errors[u] = r.error + r.err + r.out;
      flood_sent[u] = sent + refused;
      flood_refused[u] = refused;
    });
  }
  for (auto& t : flooders) t.join();
  {
    std::lock_guard<std::mutex> lock(m);
    flood_end_ns = transport::monotonic_ns();
  }
  // The daemon's threads while the flood ran: CPU and run-queue wait per second of wall time.
  nlohmann::ordered_json server_threads = nlohmann::ordered_json::array();
  for (const auto& t : bench::thread_rates(threads_at_start, bench::sample_threads(server.pid()),
                                           static_cast<double>(flood_end_ns - flood_start_ns) / 1e9))
    if (t.cpu_ms_per_s >= 1)
      server_threads.push_back({{"name", t.name}, {"cpu_ms_per_s", t.cpu_ms_per_s}, {"wait_ms_per_s", t.wait_ms_per_s}});
  std::this_thread::sleep_for(1000ms);
  const double rss_after = rss_mib(server.pid());
  good_stop = true;
  good.join();
  const tunesim::status_t after = status_after(transport::monotonic_ns() + 100'000'000);
  std::this_thread::sleep_for(300ms);
  bus->stop();

  std::lock_guard<std::mutex> lock(m);
  // The good client's inputs sent while the flood ran.
  std::vector<double> lat_ms;
  int64_t during = 0, during_acked = 0, all = 0, all_acked = 0;
  for (int i = 0; i < good_sent; ++i) {
    const int64_t t0 = sent_ns[static_cast<size_t>(i)], t1 = acked_ns[static_cast<size_t>(i)];
    ++all;
    if (t1 > 0) ++all_acked;
    if (t0 < flood_start_ns || t0 > flood_end_ns) continue;
    ++during;
    if (t1 > 0) {
      ++during_acked;
      lat_ms.push_back(static_cast<double>(t1 - t0) / 1e6);
    }
  }
  const Percentiles p = percentiles(lat_ms);
  // Where the ack time goes: the server's tick clock (1 kHz real time) mapped to this host's
  // clock by the earliest-arriving STATE before the flood, so an applied tick has a time. Then
  // send -> applied (the server's ingress) and applied -> ack received (the way back).
  int64_t tick_origin_ns = INT64_MAX;
  for (auto& [t, k] : states)
    if (t < flood_start_ns) tick_origin_ns = std::min(tick_origin_ns, t - k * 1'000'000);
  std::vector<double> ingress_ms, return_ms;
  for (int i = 0; i < good_sent && tick_origin_ns != INT64_MAX; ++i) {
    const auto u = static_cast<size_t>(i);
    if (sent_ns[u] < flood_start_ns || sent_ns[u] > flood_end_ns || acked_ns[u] == 0) continue;
    const int64_t applied_ns = tick_origin_ns + applied_tick[u] * 1'000'000;
    ingress_ms.push_back(static_cast<double>(applied_ns - sent_ns[u]) / 1e6);
    return_ms.push_back(static_cast<double>(acked_ns[u] - applied_ns) / 1e6);
  }
  const Percentiles pin = percentiles(ingress_ms), pret = percentiles(return_ms);
  // Tick rate from STATE ticks over the flood; the share of those STATEs this client received
  // is its own socket's loss (the acks it misses go the same way).
  int64_t t_first = 0, t_last = 0, k_first = -1, k_last = -1, states_during = 0;
  for (auto& [t, k] : states) {
    if (t < flood_start_ns || t > flood_end_ns) continue;
    ++states_during;
    if (k_first < 0) {
      t_first = t;
      k_first = k;
    }
    t_last = t;
    k_last = k;
  }
  const double rate = t_last > t_first ? static_cast<double>(k_last - k_first) / (static_cast<double>(t_last - t_first) / 1e9) : 0;
  int64_t sent_total = 0, refused_total = 0;
  for (int64_t n : flood_sent) sent_total += n;
  for (int64_t n : flood_refused) refused_total += n;
  for (const auto& e : flooder_errors)
    if (!e.empty()) out["error"] = "a flooder failed: " + e;
  const double flood_s = static_cast<double>(flood_end_ns - flood_start_ns) / 1e9;
  out["flood_seconds"] = flood_s;
  out["flooders"] = s.flooders;
  out["flood_inputs_sent"] = sent_total;
  out["flood_send_rate_hz"] = flood_s > 0 ? static_cast<double>(sent_total) / flood_s : 0;
  out["flood_publishes_refused"] = refused_total;  // DDS: the writer waited for acknowledgements in vain
  out["flood_inputs_acked"] = flood_acks;
  out["good_rate_hz"] = s.good_rate_hz;
  out["good_inputs_during_flood"] = during;
  out["good_acked_during_flood"] = during_acked;
  out["good_share_acked"] = during > 0 ? static_cast<double>(during_acked) / static_cast<double>(during) : 0;
  out["good_share_acked_whole_run"] = all > 0 ? static_cast<double>(all_acked) / static_cast<double>(all) : 0;
  out["good_ack_p50_ms"] = p.p50;
  out["good_ack_p99_ms"] = p.p99;
  out["good_ack_max_ms"] = p.max;
  out["good_send_to_applied_p50_p99_ms"] = {pin.p50, pin.p99};
  out["good_applied_to_ack_p50_p99_ms"] = {pret.p50, pret.p99};
  out["tick_rate_hz_during_flood"] = rate;
  const int64_t state_every = before.state_rate_hz > 0 ? std::lround(1000.0 / before.state_rate_hz) : 1;  // 1 kHz ticks
  out["client_state_share_received_during_flood"] =
      k_last > k_first ? static_cast<double>(states_during) / static_cast<double>((k_last - k_first) / state_every + 1) : 0;
  out["tick_rate_error_percent"] = (rate - 1000.0) / 10.0;
  const int64_t samples = after.tick_lateness_samples - before.tick_lateness_samples;
  out["ticks_later_than_0_5ms_fraction"] =
      samples > 0 ? static_cast<double>(after.tick_lateness_over_0_5ms - before.tick_lateness_over_0_5ms) / samples : 0;
  out["flood_inputs_applied_after_flood_plus_100ms"] = flood_acks_late;
  out["last_flood_ack_after_flood_end_ms"] =
      last_flood_ack_ns > flood_end_ns ? static_cast<double>(last_flood_ack_ns - flood_end_ns) / 1e6 : 0.0;
  out["rss_before_mib"] = rss_before;
  out["rss_after_mib"] = rss_after;
  out["inputs_applied"] = after.inputs_applied - before.inputs_applied;
  out["dropped_messages"] = after.dropped_messages - before.dropped_messages;
  nlohmann::ordered_json reasons = nlohmann::ordered_json::object();
  for (int32_t i = 0; i < after.reason_count; ++i) reasons[after.reasons[i]] = after.reason_counts[i];
  out["dropped_by_reason"] = reasons;
  out["server_threads_during_flood"] = server_threads;
  return out;
}

void print_human(const nlohmann::ordered_json& r) {
  for (auto it = r.begin(); it != r.end(); ++it) {
    std::printf("  %-32s %s\n", it.key().c_str(), it.value().dump().c_str());
  }
}

}  // namespace

int main(int argc, char** argv) {
  Settings s;
  CLI::App app{"tunesim-server-bench: input->ack latency and tick lateness of a real tunesim-server on loopback"};
  std::string which = "all";
  app.add_option("bench", which, "ack | lateness | flood | all (ack and lateness)")
      ->check(CLI::IsMember({"ack", "lateness", "flood", "all"}));
  app.add_option("--flood-seconds", s.flood_seconds, "flood: how long the publishers flood")->check(CLI::Range(1.0, 600.0))->capture_default_str();
  app.add_option("--flooders", s.flooders, "flood: publishers")->check(CLI::Range(1, 16))->capture_default_str();
  app.add_option("--good-rate-hz", s.good_rate_hz, "flood: the well-behaved client's input rate")->check(CLI::Range(1.0, 1000.0))->capture_default_str();
  app.add_option("--transport", s.transport, "lcm | dds | both")->check(CLI::IsMember({"lcm", "dds", "both"}))->capture_default_str();
  app.add_option("--inputs", s.inputs, "inputs for the ack bench (>= 1)")->check(CLI::Range(1, 10000000))->capture_default_str();
  app.add_option("--input-rate-hz", s.input_rate_hz, "input send rate")->check(CLI::Range(1.0, 100000.0))->capture_default_str();
  app.add_option("--seconds", s.seconds, "duration of the lateness bench")->check(CLI::Range(1.0, 3600.0))->capture_default_str();
  app.add_option("--lcm-port", s.lcm_port, "LCM multicast port for the bench server")->capture_default_str();
  app.add_option("--dds-domain", s.dds_domain, "DDS domain for the bench server")->check(CLI::Range(0, 230))->capture_default_str();
  app.add_option("--server", s.server, "tunesim-server binary (default: next to this program)");
  app.add_option("--server-nice", s.server_nice, "pass --nice N to the server (e.g. -10 on a busy machine)")
      ->check(CLI::Range(-20, 19))->capture_default_str();
  app.add_option("--server-rt-priority", s.server_rt_priority, "pass --rt-priority N to the server (SCHED_FIFO sim thread)")
      ->check(CLI::Range(0, 99))->capture_default_str();
  app.add_option("--server-recv-buf-bytes", s.server_recv_buf_bytes,
                 "LCM: the server's socket receive buffer (recv_buf_size in its URL; 0 = default)")
      ->check(CLI::Range(0, 1 << 30))->capture_default_str();
  app.add_option("--client-recv-buf-bytes", s.client_recv_buf_bytes,
                 "LCM: the bench clients' socket receive buffer (0 = default)")
      ->check(CLI::Range(0, 1 << 30))->capture_default_str();
  app.add_flag("--json", s.json, "print one JSON object");
  CLI11_PARSE(app, argc, argv);
  if (s.server.empty()) s.server = self_dir() + "/tunesim-server";
  if (access(s.server.c_str(), X_OK) != 0) {
    std::fprintf(stderr, "tunesim-server-bench: server = '%s' is not an executable\n", s.server.c_str());
    return 1;
  }
  std::vector<std::string> kinds = s.transport == "both" ? std::vector<std::string>{"lcm", "dds"}
                                                          : std::vector<std::string>{s.transport};
  nlohmann::ordered_json all;
  all["server_nice"] = s.server_nice;
  bool failed = false;
  for (const auto& k : kinds) {
    if (which == "ack" || which == "all") {
      auto r = bench_ack(s, k);
      failed = failed || r.contains("error");
      all["ack"][k] = r;
      if (!s.json) {
        std::printf("ack latency, %s, %d inputs at %.0f Hz, server real time 1 kHz:\n", k.c_str(), s.inputs, s.input_rate_hz);
        print_human(r);
      }
    }
    if (which == "flood") {
      auto r = bench_flood(s, k);
      failed = failed || r.contains("error");
      all["flood"][k] = r;
      if (!s.json) {
        std::printf("flood, %s, %d publishers for %.0f s + one client at %.0f Hz, server real time 1 kHz:\n", k.c_str(),
                    s.flooders, s.flood_seconds, s.good_rate_hz);
        print_human(r);
      }
    }
    if (which == "lateness" || which == "all") {
      auto r = bench_lateness(s, k);
      failed = failed || r.contains("error");
      all["lateness"][k] = r;
      if (!s.json) {
        std::printf("tick lateness, %s, %.0f s, STATE every tick:\n", k.c_str(), s.seconds);
        print_human(r);
      }
    }
  }
  if (s.json) std::printf("%s\n", all.dump().c_str());
  return failed ? 1 : 0;
}
