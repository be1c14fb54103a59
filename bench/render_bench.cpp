// tunesim-render-bench: frames per second and latency (p50 / p99) of in-process rendering
// (Renderer::render: draw, read back, flip, HUD, encode) for a list of sizes, on the gym lap.
// Prints figures; never asserts timings.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <iostream>
#include <string>
#include <variant>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "sim_server/config/data_path.hpp"
#include "sim_server/config/track_file.hpp"
#include "sim_server/config/tuning_file.hpp"
#include "sim_server/core/world_step.hpp"
#include "sim_server/render/renderer.hpp"
#include "sim_server/tuning/solver.hpp"

using namespace tunesim;

namespace {

// CPU time of the whole process (all llvmpipe threads), ms: robust to other load on the machine.
double process_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec / 1e6;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5));
  return v[i];
}

bool parse_size(const std::string& s, int* w, int* h) {
  return std::sscanf(s.c_str(), "%dx%d", w, h) == 2;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"tunesim-render-bench: in-process OSMesa frame rendering speed (fps, latency p50/p99)"};
  std::vector<std::string> sizes = {"640x360", "1280x720"};
  int frames = 120;
  std::string format = "png";
  std::string camera = "chase";
  int png_level = 1;
  std::string png_filter = "sub";
  std::string track_path = default_data_path("tracks/gym.toml");
  std::string tuning_path = default_data_path("tunings/default.toml");
  std::string save_dir;
  std::string png_strategy = "default";
  bool json = false;
  bool profile = false;
  app.add_option("--size", sizes, "frame sizes WxH (16..1920 x 16..1080)");
  app.add_option("--frames", frames, "frames per size")->check(CLI::Range(1, 100000));
  app.add_option("--format", format, "png | raw")->check(CLI::IsMember({"png", "raw"}));
  app.add_option("--camera", camera, "chase | orbit | top_down")->check(CLI::IsMember({"chase", "orbit", "top_down"}));
  app.add_option("--png-level", png_level, "zlib compression level")->check(CLI::Range(0, 9));
  app.add_option("--png-filter", png_filter, "none | sub | up | paeth | all")
      ->check(CLI::IsMember({"none", "sub", "up", "paeth", "all"}));
  app.add_option("--png-strategy", png_strategy, "rle | default (zlib strategy)")
      ->check(CLI::IsMember({"rle", "default"}));
  app.add_option("--track", track_path, "track file");
  app.add_option("--tuning", tuning_path, "tuning file");
  app.add_option("--save-dir", save_dir, "write the last frame of each size there");
  app.add_flag("--json", json, "print the figures as JSON");
  app.add_flag("--profile", profile, "also time each render phase (adds a glFinish per phase)");
  CLI11_PARSE(app, argc, argv);

  auto track_or = load_track_file(track_path);
  if (auto* e = track_or.if_error()) {
    std::cerr << "error: " << e->message << "\n";
    return 2;
  }
  const Track track = std::move(*track_or);
  auto tuning_or = load_tuning_file(tuning_path);
  if (auto* e = tuning_or.if_error()) {
    std::cerr << "error: " << e->message << "\n";
    return 2;
  }
  SolveResult solved = solve(*tuning_or);
  if (!solved.ok) {
    std::cerr << "error: tuning " << tuning_path << " does not solve\n";
    return 2;
  }

  RendererOptions options;
  options.png.compression_level = png_level;
  options.profile_phases = profile;
  options.png.run_length = png_strategy == "rle";
  const std::pair<const char*, PngFilter> filters[] = {{"none", PngFilter::None}, {"sub", PngFilter::Sub},
                                                       {"up", PngFilter::Up}, {"paeth", PngFilter::Paeth},
                                                       {"all", PngFilter::All}};
  for (auto& [n, f] : filters)
    if (png_filter == n) options.png.filter = f;
  Renderer renderer(options);
  const auto init_t0 = std::chrono::steady_clock::now();
  if (std::string e = renderer.init().message(); !e.empty()) {
    std::cerr << "error: " << e << "\n";
    return 1;
  }
  renderer.set_scene(build_scene_geometry(track));
  const double init_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - init_t0).count();

  World world = make_world(track, solved.physics);
  TickInputs inputs;
  inputs.values.throttle = 0.5;
  TickReport report;
  for (int i = 0; i < 500; ++i) step_world(world, track, inputs, report);

  nlohmann::json out;
  out["gl"] = renderer.gl_description();
  const char* lp = std::getenv("LP_NUM_THREADS");
  out["lp_num_threads"] = lp ? lp : "default";
  out["init_ms"] = init_ms;
  out["format"] = format;
  out["camera"] = camera;
  out["png_level"] = png_level;
  out["png_filter"] = png_filter;
  out["png_strategy"] = png_strategy;
  out["results"] = nlohmann::json::array();
  int failures = 0;
  for (const std::string& size : sizes) {
    FrameParams p;
    if (!parse_size(size, &p.width, &p.height)) {
      std::cerr << "error: --size " << size << " is not WxH\n";
      return 2;
    }
    p.format = format == "png" ? FrameFormat::Png : FrameFormat::RawRgba;
    p.camera = camera == "orbit" ? CameraKind::Orbit : camera == "top_down" ? CameraKind::TopDown : CameraKind::Chase;
    if (auto v = validate_frame_params(p); !v) {
      std::cerr << "error: " << v.error().message << "\n";
      return 2;
    }
    renderer.render(world, {}, p);  // warm-up (framebuffer allocation, shader variants)
    std::vector<double> latency_ms;
    RenderPhaseTimes phase_sum;
    size_t bytes = 0;
    FrameResult last;
    const auto t0 = std::chrono::steady_clock::now();
    double cpu_ms = 0;
    for (int i = 0; i < frames; ++i) {
      for (int k = 0; k < 16; ++k) step_world(world, track, inputs, report);  // not timed: ~0.1 ms
      const auto f0 = std::chrono::steady_clock::now();
      const double c0 = process_cpu_ms();
      last = renderer.render(world, {}, p);
      cpu_ms += process_cpu_ms() - c0;
      latency_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - f0).count());
      if (!last.ok) ++failures;
      const RenderPhaseTimes& ph = renderer.last_phase_times();
      phase_sum.sky_ms += ph.sky_ms;
      phase_sum.surface_ms += ph.surface_ms;
      phase_sum.shapes_ms += ph.shapes_ms;
      phase_sum.readback_ms += ph.readback_ms;
      phase_sum.encode_ms += ph.encode_ms;
      phase_sum.translucent_ms += ph.translucent_ms;
      bytes += last.bytes.size();
    }
    const double total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    double render_only = 0;
    for (double v : latency_ms) render_only += v;
    nlohmann::json r;
    r["size"] = size;
    r["frames"] = frames;
    r["fps"] = frames / (render_only / 1000.0);
    r["latency_p50_ms"] = percentile(latency_ms, 0.50);
    r["latency_p99_ms"] = percentile(latency_ms, 0.99);
    r["latency_max_ms"] = percentile(latency_ms, 1.0);
    r["mean_bytes"] = static_cast<double>(bytes) / frames;
    r["cpu_ms_per_frame"] = cpu_ms / frames;
    r["wall_s"] = total_s;
    if (profile)
      r["phase_mean_ms"] = {{"lines_sky", phase_sum.sky_ms / frames},
                            {"translucent", phase_sum.translucent_ms / frames},         {"surface", phase_sum.surface_ms / frames},
                            {"shapes", phase_sum.shapes_ms / frames},   {"readback", phase_sum.readback_ms / frames},
                            {"encode", phase_sum.encode_ms / frames}};
    out["results"].push_back(r);
    if (!save_dir.empty() && last.ok) {
      const std::string path = save_dir + "/render_bench_" + size + (format == "png" ? ".png" : ".rgba");
      std::ofstream(path, std::ios::binary)
          .write(reinterpret_cast<const char*>(last.bytes.data()), static_cast<std::streamsize>(last.bytes.size()));
    }
  }
  out["failed_frames"] = failures;
  if (json) {
    std::cout << out.dump(2) << "\n";
  } else {
    std::printf("%s; LP_NUM_THREADS=%s; %s, camera %s, png level %d filter %s strategy %s\n",
                renderer.gl_description().c_str(), lp ? lp : "default", format.c_str(), camera.c_str(), png_level,
                png_filter.c_str(), png_strategy.c_str());
    for (const auto& r : out["results"])
      std::printf("%-10s %6.1f fps  p50 %6.2f ms  p99 %6.2f ms  max %6.2f ms  cpu %6.2f ms/frame  %8.0f bytes/frame\n",
                  r["size"].get<std::string>().c_str(), r["fps"].get<double>(), r["latency_p50_ms"].get<double>(),
                  r["latency_p99_ms"].get<double>(), r["latency_max_ms"].get<double>(),
                  r["cpu_ms_per_frame"].get<double>(), r["mean_bytes"].get<double>());
    if (profile)
      for (const auto& r : out["results"]) {
        std::printf("%-10s phases (mean ms):", r["size"].get<std::string>().c_str());
        for (auto& [k, v] : r["phase_mean_ms"].items()) std::printf(" %s %.2f", k.c_str(), v.get<double>());
        std::printf("\n");
      }
    if (failures) std::printf("%d frames failed\n", failures);
  }
  return failures ? 1 : 0;
}
