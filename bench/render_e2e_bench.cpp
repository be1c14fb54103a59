// tunesim-render-e2e-bench: frames end to end over the bus, as a client sees them: FRAME_REQUEST
// -> FRAME received, crc32 checked and the PNG decoded. Reports fps, latency p50 / p99 per size
// and the server's tick lateness (STATUS p50 / p99 / max) while frames stream. Starts its own
// tunesim-server (real time) on a private LCM port unless --no-spawn. Prints figures only.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <tunesim/frame_request_t.hpp>
#include <tunesim/frame_t.hpp>
#include <tunesim/reply_t.hpp>
#include <tunesim/request_t.hpp>
#include <tunesim/status_t.hpp>

#include "msgs/channels.hpp"
#include "sim_server/render/png_codec.hpp"
#include "bench/bench_key.hpp"
#include "bench/proc_threads.hpp"
#include "sim_server/transport/bus_factory.hpp"
#include "sim_server/transport/lcm_codec.hpp"
#include "tests/support/child_process.hpp"

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

namespace {

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5))];
}

struct Inbox {
  std::mutex mutex;
  std::condition_variable cv;
  std::deque<std::pair<tunesim::frame_t, int64_t>> frames;  // with receive time
  std::vector<tunesim::status_t> statuses;
  std::map<int64_t, tunesim::reply_t> replies;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"tunesim-render-e2e-bench: frames over the bus end to end (fps, latency, tick lateness)"};
  std::vector<std::string> sizes = {"640x360", "1280x720"};
  double seconds = 8;
  int inflight = 2;
  double fps = 0;  // 0: as fast as the in-flight window allows
  std::string transport_name = "lcm";
  std::string lcm_url = "udpm://239.255.76.67:7940?ttl=0&recv_buf_size=4194304";
  int dds_domain = 69;
  bool no_spawn = false;
  std::string server = std::string(TUNESIM_BIN_DIR_FOR_BENCH) + "/tunesim-server";
  std::string format = "png";
  std::vector<std::string> server_args;
  bool json = false;
  double idle_seconds = 3;
  app.add_option("--size", sizes, "frame sizes WxH");
  app.add_option("--idle-seconds", idle_seconds, "tick lateness baseline with no frames first (0 = skip)")
      ->check(CLI::Range(0.0, 600.0));
  app.add_option("--seconds", seconds, "streaming time per size")->check(CLI::Range(1.0, 600.0));
  app.add_option("--inflight", inflight, "requests outstanding at once")->check(CLI::Range(1, 16));
  app.add_option("--fps", fps, "ask for at most this many frames per second (0 = as fast as they come)")
      ->check(CLI::Range(0.0, 1000.0));
  app.add_option("--transport", transport_name, "lcm | dds")->check(CLI::IsMember({"lcm", "dds"}));
  app.add_option("--lcm-url", lcm_url, "LCM URL (a private port by default)");
  app.add_option("--dds-domain", dds_domain, "DDS domain id");
  app.add_option("--format", format, "png | raw")->check(CLI::IsMember({"png", "raw"}));
  app.add_flag("--no-spawn", no_spawn, "use a server already running on that URL / domain");
  app.add_option("--server", server, "tunesim-server executable to start");
  std::string key_file;
  app.add_option("--key-file", key_file,
                 "authentication key (default: a fresh one for the spawned server; with --no-spawn the user's key)");
  app.add_option("--server-arg", server_args, "extra argument for the server (repeatable)");
  app.add_flag("--json", json, "print the figures as JSON");
  bool own_session = true;
  app.add_flag("!--same-session", own_session,
               "start the server in this bench's session (shares the scheduler's per-session group with it)");
  CLI11_PARSE(app, argc, argv);

  pid_t child = -1;
  tunesim::test::ChildProcess server_process;
  if (!no_spawn) {
    if (key_file.empty()) key_file = tunesim::bench::bench_key_file();
    std::vector<std::string> args = {server, "--transport", transport_name, "--key-file", key_file};
    if (transport_name == "lcm") args.insert(args.end(), {"--lcm-url", lcm_url});
    else args.insert(args.end(), {"--dds-domain", std::to_string(dds_domain)});
    for (auto& a : server_args) args.push_back(a);
    // Its own session, as a daemon runs (tunesim-server --daemon does the same): the scheduler
    // groups CPU time per session (autogroup), and this bench's PNG decoding is not the daemon's.
    tunesim::test::SpawnOptions spawn;
    spawn.new_session = own_session;
    spawn.stderr_path = "/tmp/tunesim-render-e2e-bench-server.log";
    std::string spawn_error;
    if (server_process.start(args, spawn, &spawn_error)) child = server_process.pid();
    else std::cerr << "error: " << spawn_error << "\n";
  }
  auto cleanup = [&] { server_process.stop(std::chrono::seconds(30)); };  // SIGTERM; SIGKILL if it hangs

  tunesim::transport::TransportOptions to;
  to.transport = transport_name;
  to.lcm_url = lcm_url;
  to.dds_domain = dds_domain;
  to.sign_key = tunesim::bench::load_bench_key(key_file.empty() ? tunesim::transport::default_key_path() : key_file);
  auto made = tunesim::transport::make_bus(to);
  if (auto* e = made.if_error()) {
    std::cerr << "error: " << e->message << "\n";
    cleanup();
    return 1;
  }
  std::unique_ptr<tunesim::transport::Bus> bus = std::move(*made);
  const std::string client_id = "render-e2e-bench-" + std::to_string(getpid());
  auto ch = [](std::string_view n) { return tunesim::channels::name(tunesim::channels::kDefaultInstance, n); };
  Inbox in;
  bus->subscribe(ch(tunesim::channels::kFrame), [&](const tunesim::transport::ReceivedMessage& m) {
    tunesim::frame_t f;
    if (!tunesim::transport::decode_message(m, f) || f.client_id != client_id) return;
    std::lock_guard<std::mutex> lock(in.mutex);
    in.frames.emplace_back(std::move(f), m.receive_time_ns);
    in.cv.notify_all();
  });
  bus->subscribe(ch(tunesim::channels::kStatus), [&](const tunesim::transport::ReceivedMessage& m) {
    tunesim::status_t s;
    if (!tunesim::transport::decode_message(m, s)) return;
    std::lock_guard<std::mutex> lock(in.mutex);
    in.statuses.push_back(s);
    in.cv.notify_all();
  });
  bus->subscribe(ch(tunesim::channels::kReply), [&](const tunesim::transport::ReceivedMessage& m) {
    tunesim::reply_t r;
    if (!tunesim::transport::decode_message(m, r) || r.client_id != client_id) return;
    std::lock_guard<std::mutex> lock(in.mutex);
    in.replies[r.request_id] = r;
    in.cv.notify_all();
  });
  if (std::string e = bus->start().message(); !e.empty()) {
    std::cerr << "error: " << e << "\n";
    cleanup();
    return 1;
  }
  int64_t next_id = 1;
  // Wait for the server: GET_STATUS until it replies.
  {
    bool ready = false;
    const auto deadline = Clock::now() + 20s;
    while (!ready && Clock::now() < deadline) {
      tunesim::request_t r{};
      r.client_id = client_id;
      r.request_id = next_id++;
      r.kind = tunesim::request_t::GET_STATUS;
      r.from_tick = r.to_tick = -1;
      r.factor = 1;
      (void)tunesim::transport::publish_message(*bus, ch(tunesim::channels::kRequest), r);
      std::unique_lock<std::mutex> lock(in.mutex);
      ready = in.cv.wait_for(lock, 300ms, [&] { return in.replies.count(r.request_id) > 0; });
    }
    if (!ready) {
      std::cerr << "error: no server answered on " << (transport_name == "lcm" ? lcm_url : "dds") << "\n";
      bus->stop();
      cleanup();
      return 1;
    }
  }

  // Worst STATUS figures (1 s windows) among statuses[from..].
  auto lateness = [&](size_t from) {
    std::lock_guard<std::mutex> lock(in.mutex);
    nlohmann::json j;
    double p50 = 0, p99 = 0, mx = 0, rtf = 0;
    size_t n = 0;
    for (size_t i = from; i < in.statuses.size(); ++i, ++n) {
      p50 = std::max(p50, in.statuses[i].tick_lateness_p50_ms);
      p99 = std::max(p99, in.statuses[i].tick_lateness_p99_ms);
      mx = std::max(mx, in.statuses[i].tick_lateness_max_ms);
      rtf += in.statuses[i].real_time_factor;
    }
    j["status_samples"] = n;
    // Run-wide share of ticks later than 0.5 ms, as for the stream below: what the machine's
    // own load costs with no frames.
    const size_t last = in.statuses.size() - 1;
    const int64_t samples = n > 1 ? in.statuses[last].tick_lateness_samples - in.statuses[from].tick_lateness_samples : 0;
    j["tick_lateness_run_fraction_over_0_5ms"] =
        samples > 0 ? static_cast<double>(in.statuses[last].tick_lateness_over_0_5ms -
                                          in.statuses[from].tick_lateness_over_0_5ms) / samples
                    : 0.0;
    j["tick_lateness_p50_ms_worst"] = p50;
    j["tick_lateness_p99_ms_worst"] = p99;
    j["tick_lateness_max_ms"] = mx;
    j["real_time_factor_mean"] = n ? rtf / n : 0.0;
    return j;
  };
  nlohmann::json out;
  if (idle_seconds > 0) {
    size_t from = 0;
    {
      std::lock_guard<std::mutex> lock(in.mutex);
      from = in.statuses.size();
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(idle_seconds));
    out["idle"] = lateness(from);
  }
  out["transport"] = transport_name;
  out["inflight"] = inflight;
  out["fps_asked"] = fps;
  out["format"] = format;
  out["results"] = nlohmann::json::array();
  for (const std::string& size : sizes) {
    int w = 0, h = 0;
    if (std::sscanf(size.c_str(), "%dx%d", &w, &h) != 2) {
      std::cerr << "error: --size " << size << " is not WxH\n";
      bus->stop();
      cleanup();
      return 2;
    }
    tunesim::frame_request_t req{};
    req.client_id = client_id;
    req.width = w;
    req.height = h;
    req.camera = tunesim::frame_request_t::CAMERA_CHASE;
    req.format = format == "png" ? tunesim::frame_request_t::FORMAT_PNG : tunesim::frame_request_t::FORMAT_RAW_RGBA;
    req.eye_m[2] = 10;
    req.hud = true;
    std::map<int64_t, int64_t> sent_ns;  // request id -> send time
    std::vector<double> latency_ms, render_ms;
    int ok = 0, errors = 0, corrupt = 0, lost = 0;
    size_t status_from = 0;
    {
      std::lock_guard<std::mutex> lock(in.mutex);
      in.frames.clear();
      status_from = in.statuses.size();
    }
    const auto t0 = Clock::now();
    const auto threads_before = child > 0 ? tunesim::bench::sample_threads_with_children(child) : std::map<int, tunesim::bench::ThreadSample>{};
    int sent_count = 0;
    auto send = [&] {
      if (fps > 0) std::this_thread::sleep_until(t0 + std::chrono::duration_cast<Clock::duration>(
                                                          std::chrono::duration<double>(sent_count / fps)));
      ++sent_count;
      req.request_id = next_id++;
      sent_ns[req.request_id] = tunesim::transport::monotonic_ns();
      (void)tunesim::transport::publish_message(*bus, ch(tunesim::channels::kFrameRequest), req);
    };
    const auto end = t0 + std::chrono::duration<double>(seconds);
    for (int i = 0; i < inflight; ++i) send();
    while (Clock::now() < end) {
      std::pair<tunesim::frame_t, int64_t> got;
      {
        std::unique_lock<std::mutex> lock(in.mutex);
        if (!in.cv.wait_for(lock, 1s, [&] { return !in.frames.empty(); })) {
          // Lost (a dropped datagram or a refused request): forget what is outstanding, resend.
          lost += static_cast<int>(sent_ns.size());
          sent_ns.clear();
          lock.unlock();
          for (int i = 0; i < inflight; ++i) send();
          continue;
        }
        got = std::move(in.frames.front());
        in.frames.pop_front();
      }
      auto it = sent_ns.find(got.first.request_id);
      if (it == sent_ns.end()) continue;  // a late reply to a forgotten request
      const int64_t sent = it->second;
      sent_ns.erase(it);
      const tunesim::frame_t& f = got.first;
      if (!f.ok) {
        ++errors;
      } else if (static_cast<int64_t>(::crc32(0L, f.data.data(), static_cast<uInt>(f.data.size()))) != f.crc32 ||
                 f.size != static_cast<int32_t>(f.data.size())) {
        ++corrupt;
      } else {
        bool decoded = true;
        if (f.format == tunesim::frame_request_t::FORMAT_PNG) {
          const auto img = tunesim::decode_png(f.data.data(), f.data.size());
          decoded = img && img->width == w && img->height == h;
        }
        if (decoded) {
          ++ok;
          latency_ms.push_back((tunesim::transport::monotonic_ns() - sent) / 1e6);
          render_ms.push_back(f.render_ms);
        } else {
          ++corrupt;
        }
      }
      send();
    }
    const double wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
    nlohmann::json threads = nlohmann::json::array();
    if (child > 0)
      for (const auto& t : tunesim::bench::thread_rates(threads_before, tunesim::bench::sample_threads_with_children(child), wall_s))
        threads.push_back({{"tid", t.tid},
                           {"name", t.name},
                           {"policy", tunesim::bench::policy_name(t.policy)},
                           {"cpu_ms_per_s", t.cpu_ms_per_s},
                           {"runqueue_wait_ms_per_s", t.wait_ms_per_s},
                           {"voluntary_switches_per_s", t.voluntary_per_s},
                           {"involuntary_switches_per_s", t.involuntary_per_s}});
    // Let the in-flight requests drain so they do not leak into the next size.
    std::this_thread::sleep_for(300ms);
    std::vector<tunesim::status_t> during;
    {
      std::lock_guard<std::mutex> lock(in.mutex);
      during.assign(in.statuses.begin() + static_cast<long>(status_from), in.statuses.end());
    }
    double lat_p50 = 0, lat_p99 = 0, lat_max = 0, rtf = 0;
    for (const auto& s : during) {
      lat_p50 = std::max(lat_p50, s.tick_lateness_p50_ms);
      lat_p99 = std::max(lat_p99, s.tick_lateness_p99_ms);
      lat_max = std::max(lat_max, s.tick_lateness_max_ms);
      rtf += s.real_time_factor;
    }
    nlohmann::json r;
    r["size"] = size;
    r["seconds"] = wall_s;
    r["frames_ok"] = ok;
    r["fps"] = ok / wall_s;
    r["latency_p50_ms"] = percentile(latency_ms, 0.5);
    r["latency_p99_ms"] = percentile(latency_ms, 0.99);
    r["server_render_p50_ms"] = percentile(render_ms, 0.5);
    r["error_replies"] = errors;
    r["corrupt"] = corrupt;
    r["lost"] = lost;
    r["status_samples"] = during.size();
    r["tick_lateness_p50_ms_worst"] = lat_p50;
    r["tick_lateness_p99_ms_worst"] = lat_p99;
    r["tick_lateness_max_ms"] = lat_max;
    r["real_time_factor_mean"] = during.empty() ? 0 : rtf / during.size();
    // Over the whole stream: its p99 is under 0.5 ms exactly when < 1% of ticks were later.
    const int64_t samples = during.size() > 1 ? during.back().tick_lateness_samples - during.front().tick_lateness_samples : 0;
    const double late = samples > 0 ? static_cast<double>(during.back().tick_lateness_over_0_5ms -
                                                          during.front().tick_lateness_over_0_5ms) / samples : 0;
    r["tick_lateness_run_fraction_over_0_5ms"] = late;
    r["tick_lateness_run_p99_below_0_5ms"] = samples > 0 && late < 0.01;
    r["server_threads"] = threads;  // per thread of the spawned server and its renderer process while streaming (/proc)
    out["results"].push_back(r);
  }
  bus->stop();
  cleanup();
  if (json) {
    std::cout << out.dump(2) << "\n";
  } else {
    std::printf("end to end over %s, %d in flight, %s", transport_name.c_str(), inflight, format.c_str());
    if (fps > 0) std::printf(", at most %g fps asked", fps);
    std::printf("\n");
    if (out.contains("idle"))
      std::printf("no frames (baseline): tick lateness (worst 1 s window) p50 %.3f p99 %.3f max %.3f ms; ticks later "
                  "than 0.5 ms %.3f%%\n",
                  out["idle"]["tick_lateness_p50_ms_worst"].get<double>(),
                  out["idle"]["tick_lateness_p99_ms_worst"].get<double>(),
                  out["idle"]["tick_lateness_max_ms"].get<double>(),
                  100 * out["idle"]["tick_lateness_run_fraction_over_0_5ms"].get<double>());
    for (const auto& r : out["results"])
      std::printf(
          "%-10s %6.1f fps  latency p50 %6.2f ms p99 %6.2f ms  server render p50 %6.2f ms  lost %d err %d corrupt %d | "
          "tick lateness (worst 1 s window) p50 %.3f p99 %.3f max %.3f ms, real-time factor %.3f; "
          "ticks later than 0.5 ms over the stream %.3f%% (run p99 %s 0.5 ms)\n",
          r["size"].get<std::string>().c_str(), r["fps"].get<double>(), r["latency_p50_ms"].get<double>(),
          r["latency_p99_ms"].get<double>(), r["server_render_p50_ms"].get<double>(), r["lost"].get<int>(),
          r["error_replies"].get<int>(), r["corrupt"].get<int>(), r["tick_lateness_p50_ms_worst"].get<double>(),
          r["tick_lateness_p99_ms_worst"].get<double>(), r["tick_lateness_max_ms"].get<double>(),
          r["real_time_factor_mean"].get<double>(), 100 * r["tick_lateness_run_fraction_over_0_5ms"].get<double>(),
          r["tick_lateness_run_p99_below_0_5ms"].get<bool>() ? "<" : ">=");
    for (const auto& r : out["results"])
      for (const auto& t : r["server_threads"])
        if (t["cpu_ms_per_s"].get<double>() >= 0.5 || t["runqueue_wait_ms_per_s"].get<double>() >= 0.5)
          std::printf("  server thread %-28s %-5s cpu %7.1f ms/s  run-queue wait %6.1f ms/s  switches %7.0f/s voluntary "
                      "%6.0f/s involuntary\n",
                      t["name"].get<std::string>().c_str(), t["policy"].get<std::string>().c_str(),
                      t["cpu_ms_per_s"].get<double>(), t["runqueue_wait_ms_per_s"].get<double>(),
                      t["voluntary_switches_per_s"].get<double>(), t["involuntary_switches_per_s"].get<double>());
  }
  return 0;
}
