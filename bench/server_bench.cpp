// tunesim-server-bench: end-to-end figures of the daemon on loopback (issue 3, section 7).
//   ack:      publish INPUT -> INPUT_ACK received, p50 / p99 / max over N inputs sent at a fixed
//             rate to a real-time 1 kHz server.
//   lateness: tick lateness p50 / p99 (from STATUS, per 1 s window) and achieved tick rate
//             (ticks seen in STATE over the wall time) with STATE published every tick.
// Starts build/bin/tunesim-server itself on its own LCM port / DDS domain. Prints figures
// (--json for one JSON object); never asserts. Exit status 0, or 1 when the server failed.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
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
#include "sim_server/transport/bus_factory.hpp"
#include "sim_server/transport/lcm_bus.hpp"
#include "sim_server/transport/lcm_codec.hpp"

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
};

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
  o.lcm_url = transport::lcm_url_for_port(s.lcm_port);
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
      args.push_back(transport::lcm_url_for_port(s.lcm_port));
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
    pid_ = fork();
    if (pid_ == 0) {
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(argv[0], argv.data());
      _exit(127);
    }
  }
  ~Child() {
    if (pid_ <= 0) return;
    kill(pid_, SIGTERM);
    int st;
    waitpid(pid_, &st, 0);
  }

 private:
  pid_t pid_ = -1;
};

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
  const int sub = bus.subscribe(channels::name("sim", "REPLY"), [&](const transport::ReceivedMessage& msg) {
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
    transport::publish_message(bus, channels::name("sim", "REQUEST"), req);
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
  std::string err;
  auto bus = transport::make_bus(transport_options(s, kind), &err);
  if (!bus) {
    out["error"] = err;
    return out;
  }
  const std::string id = "bench-ack-" + std::to_string(getpid());
  std::mutex m;
  std::vector<int64_t> sent_ns(static_cast<size_t>(s.inputs), 0);
  std::vector<double> latency_ms;
  latency_ms.reserve(static_cast<size_t>(s.inputs));
  int64_t rejected = 0;
  std::atomic<int64_t> acked{0};
  bus->subscribe(channels::name("sim", "INPUT_ACK"), [&](const transport::ReceivedMessage& msg) {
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
  bus->start();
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
    bus->publish(channels::name("sim", "INPUT"), bytes.data(), bytes.size());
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
  std::string err;
  auto bus = transport::make_bus(transport_options(s, kind), &err);
  if (!bus) {
    out["error"] = err;
    return out;
  }
  std::mutex m;
  bool measuring = false;
  int64_t first_tick = -1, last_tick = -1, first_ns = 0, last_ns = 0, states = 0;
  std::vector<double> p50s, p99s, maxes, rates;
  int64_t samples_first = -1, samples_last = 0, late_first = 0, late_last = 0;  // STATUS totals
  bus->subscribe(channels::name("sim", "STATE"), [&](const transport::ReceivedMessage& msg) {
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
  bus->subscribe(channels::name("sim", "STATUS"), [&](const transport::ReceivedMessage& msg) {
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
  bus->start();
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
  app.add_option("bench", which, "ack | lateness | all")->check(CLI::IsMember({"ack", "lateness", "all"}));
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
