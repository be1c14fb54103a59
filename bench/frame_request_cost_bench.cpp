// What a frame request costs the thread that asks (the sim thread): RenderProcess::request()
// (the world copied into the job queue, a lock, a notify), timed per call with the real
// tunesim-renderer behind it, each request answered before the next; beside it the World copy
// alone, the snapshot image that the sender thread writes (not on the sim thread), and the
// in-process FrameService::request() for comparison.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <future>
#include <sstream>
#include <vector>

#include <CLI/CLI.hpp>

#include "sim_server/config/track_file.hpp"
#include "sim_server/core/world_step.hpp"
#include "sim_server/render/frame_service.hpp"
#include "sim_server/render/render_process.hpp"
#include "sim_server/render/render_wire.hpp"

namespace {
using Clock = std::chrono::steady_clock;
double us(Clock::duration d) { return std::chrono::duration<double, std::micro>(d).count(); }
double pct(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[std::min(v.size() - 1, static_cast<size_t>(q * v.size()))];
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"tunesim-frame-request-cost-bench: the caller's cost of one frame request"};
  int requests = 300;
  std::string track_path = std::string(TUNESIM_SOURCE_DIR_FOR_BENCH) + "/data/tracks/gym.toml";
  app.add_option("--requests", requests, "requests through the renderer process")->check(CLI::Range(1, 100000));
  CLI11_PARSE(app, argc, argv);

  std::ifstream f(track_path);
  std::ostringstream text;
  text << f.rdbuf();
  auto track = tunesim::parse_track_toml(text.str(), track_path);
  if (auto* e = track.if_error()) {
    std::fprintf(stderr, "error: %s\n", e->message.c_str());
    return 1;
  }
  tunesim::World world = tunesim::make_world(*track, tunesim::PhysicsParams{});
  world.tick = 1234;

  std::vector<double> copy_us, image_us;
  const tunesim::render_wire::WorldImage image;
  std::vector<uint8_t> bytes;
  for (int i = 0; i < 10000; ++i) {
    const auto t0 = Clock::now();
    tunesim::World copy = world;
    const auto t1 = Clock::now();
    bytes.clear();
    image.save(copy, bytes);
    const auto t2 = Clock::now();
    copy_us.push_back(us(t1 - t0));
    image_us.push_back(us(t2 - t1));
  }

  tunesim::RenderProcessOptions o;
  o.program = std::string(TUNESIM_BIN_DIR_FOR_BENCH) + "/tunesim-renderer";
  o.track_toml = text.str();
  o.track_origin = track_path;
  tunesim::RenderProcess renderer(o);
  if (std::string e = renderer.start().message(); !e.empty()) {
    std::fprintf(stderr, "error: %s\n", e.c_str());
    return 1;
  }
  tunesim::FrameParams params;
  params.width = 64;
  params.height = 36;
  params.format = tunesim::FrameFormat::RawRgba;
  std::vector<double> request_us;
  int ok = 0;
  for (int i = 0; i < requests; ++i) {
    auto done = std::make_shared<std::promise<bool>>();
    auto result = done->get_future();
    const auto t0 = Clock::now();
    renderer.request(world, tunesim::FrameOverlay{}, params, [done](tunesim::FrameResult r) { done->set_value(r.ok); });
    request_us.push_back(us(Clock::now() - t0));
    ok += result.get();
  }
  renderer.stop();
  // The same through the in-process FrameService (--render-process false), for comparison.
  std::vector<double> local_us;
  {
    tunesim::FrameService local(*track);
    if (std::string e = local.start().message(); !e.empty()) std::fprintf(stderr, "in-process: %s\n", e.c_str());
    for (int i = 0; i < requests; ++i) {
      auto done = std::make_shared<std::promise<bool>>();
      auto result = done->get_future();
      const auto t0 = Clock::now();
      local.request(world, tunesim::FrameOverlay{}, params, [done](tunesim::FrameResult r) { done->set_value(r.ok); });
      local_us.push_back(us(Clock::now() - t0));
      result.get();
    }
  }
  std::printf("World (%zu bytes) copy: p50 %.2f us, p99 %.2f us\n", sizeof(tunesim::World), pct(copy_us, 0.5), pct(copy_us, 0.99));
  std::printf("snapshot image (%zu bytes, sender thread): p50 %.2f us, p99 %.2f us\n", image.bytes(), pct(image_us, 0.5),
              pct(image_us, 0.99));
  std::printf("RenderProcess::request() on the caller: p50 %.2f us, p99 %.2f us, max %.2f us (%d requests, %d frames)\n",
              pct(request_us, 0.5), pct(request_us, 0.99), pct(request_us, 1.0), requests, ok);
  std::printf("FrameService::request() (in-process) on the caller: p50 %.2f us, p99 %.2f us, max %.2f us\n",
              pct(local_us, 0.5), pct(local_us, 0.99), pct(local_us, 1.0));
  return 0;
}
