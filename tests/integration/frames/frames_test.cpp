// Frames through the real daemon: fetch, decode, check what the picture shows, determinism,
// bad requests, raw RGBA, DDS, and the tick rate while frames stream.
#include <dirent.h>
#include <signal.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <thread>
#include <variant>

#include <gtest/gtest.h>

#include "frames_harness.hpp"
#include "sim_server/config/track_file.hpp"
#include "sim_server/render/camera.hpp"
#include "sim_server/render/png_codec.hpp"
#include "sim_server/render/renderer.hpp"
#include "sim_server/render/sky_params.hpp"

namespace tunesim::frames_test {
namespace {

class FramesTest : public ::testing::Test {
 protected:
  void Start(int index, std::vector<std::string> extra = {}, const std::string& transport = "lcm") {
    ep_.transport = transport;
    ep_.index = index;
    log_ = "/tmp/tunesim-frames-test-" + std::to_string(index) + ".log";
    server_ = std::make_unique<ServerProcess>(ep_, extra, log_);
    client_ = std::make_unique<FrameClient>(ep_, "frames-test-" + std::to_string(getpid()));
    ASSERT_EQ(client_->error(), "");
    ASSERT_TRUE(client_->wait_ready()) << "server did not answer; see " << log_;
  }
  void TearDown() override {
    client_.reset();
    server_.reset();
  }
  // Pauses and steps to a settled tick; returns the STATE of that tick.
  tunesim::state_t PauseAt(int64_t steps) {
    auto p = client_->request(cli::RequestKind::Pause);
    EXPECT_TRUE(p && p->ok);
    auto s = client_->request(cli::RequestKind::Step, steps);
    EXPECT_TRUE(s && s->ok);
    // The STEP's reply comes once its last tick has run and carries that tick; a paused server
    // publishes the STATE of it (at the latest with its once-a-second repeat).
    std::optional<tunesim::state_t> last;
    if (s && s->ok) last = client_->state_at(s->tick);
    EXPECT_TRUE(last.has_value()) << "no STATE of tick " << (s ? s->tick : -1);
    EXPECT_TRUE(last && last->paused);
    return last.value_or(tunesim::state_t{});
  }
  // Fetches frames for 4 s: more than 20 arrive and the tick rate stays within [930, 1050] /s.
  void StreamAndCheckTheTickRate();
  DecodedImage Decode(const FetchedFrame& f) {
    EXPECT_TRUE(f.frame.ok) << f.frame.error;
    auto img = decode_png(f.frame.data.data(), f.frame.data.size());
    EXPECT_TRUE(img) << (img ? "" : img.error().message);
    return img ? *img : DecodedImage{};
  }

  Endpoint ep_;
  std::string log_;
  std::unique_ptr<ServerProcess> server_;
  std::unique_ptr<FrameClient> client_;
};

const uint8_t* px(const DecodedImage& img, int x, int y) { return &img.rgba[(size_t(y) * img.width + x) * 4]; }

World world_from_state(const tunesim::state_t& s) {
  World w;
  w.tick = static_cast<uint64_t>(s.tick);
  w.car.chassis.position_m = Vec3(s.position_m[0], s.position_m[1], s.position_m[2]);
  w.car.chassis.orientation =
      Quat(s.orientation_wxyz[0], s.orientation_wxyz[1], s.orientation_wxyz[2], s.orientation_wxyz[3]);
  return w;
}

TEST_F(FramesTest, ChaseFrameShowsTheCarAtTheTickItReports) {
  Start(0, {"--paused"});
  const tunesim::state_t state = PauseAt(800);
  auto f = client_->fetch(FrameClient::chase());
  ASSERT_TRUE(f) << "no frame (" << f.error().message << "); see " << log_;
  ASSERT_TRUE(f->frame.ok) << f->frame.error;
  EXPECT_EQ(f->frame.tick, state.tick);
  EXPECT_EQ(int(f->frame.format), int(tunesim::frame_request_t::FORMAT_PNG));
  DecodedImage with_car = Decode(*f);
  ASSERT_EQ(with_car.width, 640);
  ASSERT_EQ(with_car.height, 360);

  // The empty scene at the same camera, rendered here by the same renderer on the same track.
  auto track = load_track_file(std::string(TUNESIM_SOURCE_DIR) + "/data/tracks/gym.toml");
  ASSERT_TRUE(track.ok());
  Renderer renderer;
  ASSERT_EQ(renderer.init().message(), "");
  renderer.set_scene(build_scene_geometry(*track));
  const World car_world = world_from_state(state);
  FrameParams chase;
  chase.hud = false;
  const CameraPose pose = camera_pose(chase, car_world);
  World empty = car_world;
  empty.car.chassis.position_m.z() -= 1000;
  FrameParams same = chase;
  same.camera = CameraKind::Free;
  same.eye_m = pose.eye_m;
  same.target_m = pose.target_m;
  FrameResult e = renderer.render(empty, {}, same);
  ASSERT_TRUE(e.ok) << e.error;
  auto decoded = decode_png(e.bytes.data(), e.bytes.size());
  ASSERT_TRUE(decoded) << decoded.error().message;
  const DecodedImage& without_car = *decoded;
  int differing = 0, centre = 0;
  for (int y = 0; y < 360; ++y)
    for (int x = 0; x < 640; ++x) {
      const uint8_t* a = px(with_car, x, y);
      const uint8_t* b = px(without_car, x, y);
      const bool d = std::abs(a[0] - b[0]) + std::abs(a[1] - b[1]) + std::abs(a[2] - b[2]) > 30;
      differing += d;
      centre += d && std::abs(x - 320) < 110 && std::abs(y - 180) < 100;
    }
  EXPECT_GT(differing, 640 * 360 / 50) << "the car covers too few pixels";
  EXPECT_GT(centre, differing / 2) << "the differing pixels are not around the car";
}

TEST_F(FramesTest, SkyIsRedOrangeNearTheSunAndBlueVioletAwayFromIt) {
  Start(1, {"--paused"});
  const Vec3 sun = sun_direction(SkyParams{});
  auto r = FrameClient::chase();
  r.camera = tunesim::frame_request_t::CAMERA_FREE;
  r.eye_m[0] = 0, r.eye_m[1] = 0, r.eye_m[2] = 30;
  for (int i = 0; i < 3; ++i) r.target_m[i] = r.eye_m[i] + 100 * sun[i];
  auto near_sun = client_->fetch(r);
  ASSERT_TRUE(near_sun) << near_sun.error().message;
  DecodedImage a = Decode(*near_sun);
  ASSERT_FALSE(a.rgba.empty());
  for (int dx : {-60, 0, 60}) {
    const uint8_t* p = px(a, 320 + dx, 140);
    EXPECT_GT(p[0], p[2] + 40) << "rgb " << int(p[0]) << " " << int(p[1]) << " " << int(p[2]);
  }
  const Vec3 away = Vec3(-sun.x(), -sun.y(), 0.9).normalized();
  for (int i = 0; i < 3; ++i) r.target_m[i] = r.eye_m[i] + 100 * away[i];
  auto far = client_->fetch(r);
  ASSERT_TRUE(far) << far.error().message;
  DecodedImage b = Decode(*far);
  ASSERT_FALSE(b.rgba.empty());
  int blue = 0, total = 0;
  for (int y = 0; y < b.height; y += 13)
    for (int x = 0; x < b.width; x += 13) {
      blue += px(b, x, y)[2] > px(b, x, y)[0];
      ++total;
    }
  EXPECT_GT(blue, total * 95 / 100) << blue << " of " << total;
}

TEST_F(FramesTest, SameStateGivesTheSameImageAndANewStateADifferentOne) {
  Start(2, {"--paused"});
  PauseAt(500);
  auto r = FrameClient::chase();
  r.camera = tunesim::frame_request_t::CAMERA_ORBIT;
  r.orbit_angle_rad = 2.5;
  r.hud = true;
  auto a = client_->fetch(r);
  auto b = client_->fetch(r);
  ASSERT_TRUE(a && b);
  ASSERT_TRUE(a->frame.ok && b->frame.ok) << a->frame.error << b->frame.error;
  EXPECT_EQ(a->frame.tick, b->frame.tick);
  EXPECT_EQ(a->frame.data, b->frame.data);
  PauseAt(300);
  auto c = client_->fetch(r);
  ASSERT_TRUE(c && c->frame.ok);
  EXPECT_EQ(c->frame.tick, a->frame.tick + 300);
  EXPECT_NE(c->frame.data, a->frame.data);
}

TEST_F(FramesTest, BadRequestsGetAnErrorNamingTheField) {
  Start(3, {"--paused"});
  struct Case {
    tunesim::frame_request_t r;
    const char* field;
  };
  std::vector<Case> cases;
  auto r = FrameClient::chase();
  r.width = 5000;
  cases.push_back({r, "width"});
  r = FrameClient::chase();
  r.height = 8;
  cases.push_back({r, "height"});
  r = FrameClient::chase();
  r.camera = 9;
  cases.push_back({r, "camera"});
  r = FrameClient::chase();
  r.format = 5;
  cases.push_back({r, "format"});
  r = FrameClient::chase();
  r.camera = tunesim::frame_request_t::CAMERA_FREE;
  r.eye_m[0] = r.target_m[0] = 1, r.eye_m[1] = r.target_m[1] = 2, r.eye_m[2] = r.target_m[2] = 3;
  cases.push_back({r, "target"});
  r = FrameClient::chase();
  r.camera_distance_m = 0.5;
  cases.push_back({r, "camera_distance_m"});
  r = FrameClient::chase();
  r.camera_height_m = 1e4;
  cases.push_back({r, "camera_height_m"});
  for (const Case& c : cases) {
    auto f = client_->fetch(c.r);
    ASSERT_TRUE(f) << c.field << ": " << f.error().message;
    EXPECT_FALSE(f->frame.ok) << c.field;
    EXPECT_NE(f->frame.error.find(c.field), std::string::npos) << f->frame.error;
    EXPECT_EQ(f->frame.size, 0);
  }
  // Still serving after the bad ones.
  auto ok = client_->fetch(FrameClient::chase(64, 64));
  ASSERT_TRUE(ok && ok->frame.ok);
}

TEST_F(FramesTest, RawRgbaFrameHasWidthTimesHeightTimesFourBytes) {
  Start(4, {"--paused"});
  auto r = FrameClient::chase(320, 200);
  r.format = tunesim::frame_request_t::FORMAT_RAW_RGBA;
  auto f = client_->fetch(r);
  ASSERT_TRUE(f && f->frame.ok) << (f ? f->frame.error : "no frame");
  EXPECT_EQ(int(f->frame.format), int(tunesim::frame_request_t::FORMAT_RAW_RGBA));
  EXPECT_EQ(f->frame.size, 320 * 200 * 4);
  EXPECT_EQ(f->frame.width, 320);
  EXPECT_EQ(f->frame.height, 200);
  int opaque = 0;
  for (size_t i = 3; i < f->frame.data.size(); i += 4) opaque += f->frame.data[i] == 255;
  EXPECT_EQ(opaque, 320 * 200);
}

TEST_F(FramesTest, FramesTravelOverDdsToo) {
  Start(6, {"--paused"}, "dds");
  auto f = client_->fetch(FrameClient::chase(320, 180), 20000ms);
  ASSERT_TRUE(f) << "no frame over DDS (" << f.error().message << "); see " << log_;
  DecodedImage img = Decode(*f);
  EXPECT_EQ(img.width, 320);
  EXPECT_EQ(img.height, 180);
}

TEST_F(FramesTest, TheTickLoopKeepsItsRateWhileFramesStream) {
  Start(5);
  StreamAndCheckTheTickRate();
}

// The default renders in tunesim-renderer; --render-process false on the daemon's own threads.
TEST_F(FramesTest, TheTickLoopKeepsItsRateWhileFramesStreamFromTheDaemonsOwnThreads) {
  Start(8, {"--render-process", "false"});
  StreamAndCheckTheTickRate();
}

void FramesTest::StreamAndCheckTheTickRate() {
  auto first = client_->latest_state();
  ASSERT_TRUE(first.has_value());
  const auto t0 = Clock::now();
  const int64_t tick0 = first->tick;
  int frames = 0, failed = 0;
  while (Clock::now() - t0 < 4s) {
    auto f = client_->fetch(FrameClient::chase(), 3000ms);
    if (f && f->frame.ok)
      ++frames;
    else
      ++failed;
  }
  const double wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  auto last = client_->latest_state();
  ASSERT_TRUE(last.has_value());
  auto status = client_->next_status();
  ASSERT_TRUE(status.has_value());
  const double ticks_per_s = (last->tick - tick0) / wall_s;
  std::printf("streamed %d frames (%d failed) in %.2f s: %.1f fps; %.0f ticks/s; STATUS lateness p50 %.3f p99 %.3f ms\n",
              frames, failed, wall_s, frames / wall_s, ticks_per_s, status->tick_lateness_p50_ms,
              status->tick_lateness_p99_ms);
  EXPECT_GT(frames, 20);
  // Real time is 1000 ticks/s; allow STATE sampling error and a loaded machine.
  EXPECT_GT(ticks_per_s, 930.0);
  EXPECT_LT(ticks_per_s, 1050.0);
}

}  // namespace
}  // namespace tunesim::frames_test

namespace tunesim::frames_test {
namespace {

// The daemon's renderer process (tunesim-renderer, a child of the server), or -1.
pid_t renderer_pid(pid_t server) {
  DIR* proc = ::opendir("/proc");
  if (!proc) return -1;
  pid_t found = -1;
  while (const dirent* e = ::readdir(proc)) {
    const pid_t pid = static_cast<pid_t>(std::atoi(e->d_name));
    if (pid <= 0) continue;
    std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
    std::string line;
    std::getline(stat, line);
    const size_t close = line.rfind(')');
    if (close == std::string::npos || line.find("(tunesim-rendere") == std::string::npos) continue;
    std::istringstream rest(line.substr(close + 2));
    std::string state;
    pid_t ppid = 0;
    rest >> state >> ppid;
    if (ppid == server && state != "Z") found = pid;
  }
  ::closedir(proc);
  return found;
}

pid_t wait_for_renderer(pid_t server, pid_t not_this, std::chrono::milliseconds timeout) {
  const auto end = Clock::now() + timeout;
  for (;;) {
    const pid_t p = renderer_pid(server);
    if ((p > 0 && p != not_this) || Clock::now() > end) return p;
    std::this_thread::sleep_for(50ms);
  }
}

// Frames come from a child process; killing it (SIGKILL) must cost only the frame that was
// being drawn: that request gets an error FRAME, the daemon ticks on at its rate, starts a new
// renderer, and the next frame works.
TEST_F(FramesTest, AKilledRendererGivesAnErrorFrameAndTheNextFrameWorks) {
  Start(7);  // the renderer process is the default
  const pid_t server = server_->pid();
  const pid_t first = wait_for_renderer(server, -1, 10s);
  ASSERT_GT(first, 0) << "no tunesim-renderer child of the server";
  auto warm = client_->fetch(FrameClient::chase(), 10000ms);
  ASSERT_TRUE(warm && warm->frame.ok) << (warm ? warm->frame.error : warm.error().message);

  // Stopped, the renderer keeps the next request pending; then it is killed.
  ASSERT_EQ(::kill(first, SIGSTOP), 0);
  Result<FetchedFrame> during = tunesim::error("not fetched");
  std::thread fetcher([&] { during = client_->fetch(FrameClient::chase(), 5000ms); });
  std::this_thread::sleep_for(500ms);
  ASSERT_EQ(::kill(first, SIGKILL), 0);
  fetcher.join();
  ASSERT_TRUE(during) << "no FRAME for the request the killed renderer held: " << during.error().message;
  EXPECT_FALSE(during->frame.ok);
  EXPECT_NE(during->frame.error.find("renderer process was killed by signal 9"), std::string::npos) << during->frame.error;

  // The sim went on: about 1000 ticks per second across the loss (wide bounds for a loaded machine).
  auto before = client_->latest_state();
  ASSERT_TRUE(before.has_value());
  const auto t0 = Clock::now();
  std::this_thread::sleep_for(1s);
  auto after = client_->latest_state();
  ASSERT_TRUE(after.has_value());
  const double ticks_per_s = (after->tick - before->tick) / std::chrono::duration<double>(Clock::now() - t0).count();
  EXPECT_GT(ticks_per_s, 900.0);
  EXPECT_LT(ticks_per_s, 1100.0);

  // A new renderer, and frames again (retried while it starts).
  const pid_t second = wait_for_renderer(server, first, 15s);
  EXPECT_GT(second, 0);
  EXPECT_NE(second, first);
  Result<FetchedFrame> next = tunesim::error("not fetched");
  const auto deadline = Clock::now() + 20s;
  while (Clock::now() < deadline) {
    next = client_->fetch(FrameClient::chase(), 5000ms);
    if (next && next->frame.ok) break;
    std::this_thread::sleep_for(200ms);
  }
  ASSERT_TRUE(next && next->frame.ok) << (next ? next->frame.error : next.error().message);
  DecodedImage img = Decode(*next);
  EXPECT_EQ(img.width, 640);
  EXPECT_EQ(img.height, 360);
}

}  // namespace
}  // namespace tunesim::frames_test
