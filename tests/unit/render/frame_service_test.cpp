// FrameService: render thread, one callback per request on that thread, bounded queue that
// refuses instead of blocking, clean errors when OSMesa is unavailable.
#include "sim_server/render/frame_service.hpp"

#include <sys/resource.h>

#include <atomic>
#include <cstdio>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "render_fixture.hpp"
#include "sim_server/render/frame_service_options.hpp"
#include "sim_server/render/renderer.hpp"
#include "sim_server/render/scene_geometry.hpp"

namespace tunesim {
namespace {

// Collects results from callbacks; wait() blocks until n arrived (or a timeout).
struct Collector {
  std::mutex mutex;
  std::condition_variable cv;
  std::vector<FrameResult> results;
  std::vector<std::thread::id> threads;
  std::function<void(FrameResult)> callback() {
    return [this](FrameResult r) {
      std::lock_guard<std::mutex> lock(mutex);
      results.push_back(std::move(r));
      threads.push_back(std::this_thread::get_id());
      cv.notify_all();
    };
  }
  bool wait(size_t n, int timeout_s = 60) {
    std::unique_lock<std::mutex> lock(mutex);
    return cv.wait_for(lock, std::chrono::seconds(timeout_s), [&] { return results.size() >= n; });
  }
};

TEST(FrameService, RendersOnItsOwnThreadAndReportsTheTick) {
  const Track track = test::load_gym();
  FrameService service(track);
  ASSERT_EQ(service.start().message(), "");
  const World w = test::driven_world(track, 400);
  Collector c;
  FrameParams p;
  service.request(w, FrameOverlay{}, p, c.callback());
  ASSERT_TRUE(c.wait(1));
  ASSERT_TRUE(c.results[0].ok) << c.results[0].error;
  EXPECT_EQ(c.results[0].tick, 400u);
  EXPECT_NE(c.threads[0], std::this_thread::get_id());
  auto decoded = decode_png(c.results[0].bytes.data(), c.results[0].bytes.size());
  ASSERT_TRUE(decoded) << decoded.error().message;
  const DecodedImage& img = *decoded;
  EXPECT_EQ(img.width, 640);
  EXPECT_EQ(img.height, 360);
  EXPECT_GT(c.results[0].render_ms, 0);
}

TEST(FrameService, TheWorldIsCopiedAtRequestTime) {
  const Track track = test::load_gym();
  FrameService service(track);
  ASSERT_EQ(service.start().message(), "");
  World w = test::driven_world(track, 400);
  const World original = w;
  Collector c;
  FrameParams p;
  p.width = 200;
  p.height = 120;
  service.request(w, {}, p, c.callback());
  w = test::driven_world(track, 900);  // changed while the frame may still be rendering
  w.car.chassis.position_m.z() += 50;
  ASSERT_TRUE(c.wait(1));
  service.request(original, {}, p, c.callback());
  ASSERT_TRUE(c.wait(2));
  ASSERT_TRUE(c.results[0].ok && c.results[1].ok);
  EXPECT_EQ(c.results[0].bytes, c.results[1].bytes);
  EXPECT_EQ(c.results[0].tick, 400u);
}

// The render thread draws into RGBA buffers that the encoder hands back, and PNG encoding reuses
// its memory: a reused buffer (bigger or smaller than the frame, with an older frame's pixels in
// it) must give the same bytes as a fresh renderer, and once warm a frame must not fault in fresh
// pages (a new 640x360 buffer per frame was ~225 minor page faults, zlib's state ~65 more).
TEST(FrameService, ReusedBuffersGiveTheSameBytesAndNoFreshPagesPerFrame) {
  const Track track = test::load_gym();
  const World w = test::driven_world(track, 400);
  FrameParams small;
  small.width = 320;
  small.height = 180;
  FrameParams big;
  big.width = 1280;
  big.height = 720;
  const FrameParams normal;  // 640x360
  Renderer fresh;
  ASSERT_EQ(fresh.init().message(), "");
  fresh.set_scene(build_scene_geometry(track));
  const FrameResult expected = fresh.render(w, {}, normal);
  ASSERT_TRUE(expected.ok) << expected.error;

  FrameService service(track);
  ASSERT_EQ(service.start().message(), "");
  Collector c;
  const std::vector<FrameParams> order = {normal, big, normal, small, normal, normal};
  for (size_t i = 0; i < order.size(); ++i) {
    service.request(w, {}, order[i], c.callback());
    ASSERT_TRUE(c.wait(i + 1));  // one at a time: each frame gets a buffer the previous one used
  }
  for (size_t i = 0; i < order.size(); ++i) {
    ASSERT_TRUE(c.results[i].ok) << i << ": " << c.results[i].error;
    auto decoded = decode_png(c.results[i].bytes.data(), c.results[i].bytes.size());
    ASSERT_TRUE(decoded) << decoded.error().message;
    const DecodedImage& img = *decoded;
    EXPECT_EQ(img.width, order[i].width);
    EXPECT_EQ(img.height, order[i].height);
    if (order[i].width == normal.width) {
      EXPECT_EQ(c.results[i].bytes, expected.bytes) << "frame " << i;
    }
  }

  // Warm: 20 more 640x360 frames, two in flight as a streaming client asks for them, each
  // compared and dropped at once (as the daemon publishes and drops them).
  const int frames = 20;
  std::mutex m;
  std::condition_variable cv;
  int done = 0, same = 0;
  auto check = [&](FrameResult r) {
    std::lock_guard<std::mutex> lock(m);
    ++done;
    same += r.ok && r.bytes == expected.bytes;
    cv.notify_all();
  };
  rusage before{}, after{};
  getrusage(RUSAGE_SELF, &before);
  for (int asked = 0; asked < frames; ++asked) {
    std::unique_lock<std::mutex> lock(m);
    ASSERT_TRUE(cv.wait_for(lock, std::chrono::seconds(60), [&] { return asked - done < 2; }));
    lock.unlock();
    service.request(w, {}, normal, check);
  }
  {
    std::unique_lock<std::mutex> lock(m);
    ASSERT_TRUE(cv.wait_for(lock, std::chrono::seconds(60), [&] { return done == frames; }));
  }
  getrusage(RUSAGE_SELF, &after);
  const double faults_per_frame = static_cast<double>(after.ru_minflt - before.ru_minflt) / frames;
  std::printf("minor page faults per warm 640x360 frame: %.1f\n", faults_per_frame);
  EXPECT_EQ(same, frames);
#if defined(__SANITIZE_ADDRESS__)
  // ASan's allocator holds freed memory in a quarantine and hands out fresh pages instead
  // (1,382 faults per frame measured), so the page count says nothing about this code there.
  std::printf("fresh pages per frame not checked under AddressSanitizer\n");
#else
  EXPECT_LT(faults_per_frame, 40);
#endif
}

TEST(FrameService, AFullQueueRefusesWithoutBlockingAndEveryRequestGetsOneReply) {
  const Track track = test::load_gym();
  FrameServiceOptions o;
  o.max_queue_depth = 2;
  FrameService service(track, o);
  ASSERT_EQ(service.start().message(), "");
  const World w = test::driven_world(track, 100);
  Collector c;
  FrameParams p;
  p.width = 1920;
  p.height = 1080;  // slow frames, so the queue fills
  const int n = 12;
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < n; ++i) service.request(w, {}, p, c.callback());
  const double submit_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LE(service.queue_depth(), 2u);
  ASSERT_TRUE(c.wait(n));
  int ok = 0, refused = 0;
  for (const auto& r : c.results) {
    if (r.ok) {
      ++ok;
    } else {
      ++refused;
      EXPECT_NE(r.error.find("frame queue full"), std::string::npos) << r.error;
    }
  }
  EXPECT_EQ(ok + refused, n);
  EXPECT_GE(ok, 1);
  EXPECT_GE(refused, 1);
  for (auto id : c.threads) EXPECT_NE(id, std::this_thread::get_id());
  // Submitting twelve 1080p requests must not wait for rendering (two frames take > 150 ms).
  EXPECT_LT(submit_ms, 150.0);
}

TEST(FrameService, InvalidParamsAreRefusedWithTheFieldNamed) {
  const Track track = test::load_gym();
  FrameService service(track);
  ASSERT_EQ(service.start().message(), "");
  Collector c;
  FrameParams p;
  p.height = 5000;
  service.request(World{}, {}, p, c.callback());
  ASSERT_TRUE(c.wait(1));
  EXPECT_FALSE(c.results[0].ok);
  EXPECT_NE(c.results[0].error.find("height = 5000"), std::string::npos) << c.results[0].error;
  EXPECT_NE(c.threads[0], std::this_thread::get_id());
}

TEST(FrameService, StartFailureIsReportedAndRequestsGetErrors) {
  const Track track = test::load_gym();
  FrameServiceOptions o;
  o.renderer.context.osmesa_library = "libOSMesa-missing.so.1";
  FrameService service(track, o);
  const auto started = service.start();
  ASSERT_FALSE(started);
  const std::string e = started.error().message;
  EXPECT_NE(e.find("OSMesa"), std::string::npos) << e;
  EXPECT_EQ(started.error().value, "libOSMesa-missing.so.1");
  EXPECT_EQ(service.start().message(), e) << "a second start reports the same error";
  Collector c;
  service.request(World{}, {}, FrameParams{}, c.callback());
  ASSERT_TRUE(c.wait(1));
  EXPECT_FALSE(c.results[0].ok);
  EXPECT_NE(c.results[0].error.find("renderer unavailable"), std::string::npos) << c.results[0].error;
  EXPECT_TRUE(c.results[0].bytes.empty());
}

TEST(FrameService, RequestsBeforeStartOrAfterStopAreAnsweredWithAnError) {
  const Track track = test::load_gym();
  FrameService service(track);
  Collector c;
  service.request(World{}, {}, FrameParams{}, c.callback());
  ASSERT_TRUE(c.wait(1));
  EXPECT_FALSE(c.results[0].ok);
  EXPECT_NE(c.results[0].error.find("not running"), std::string::npos);
  ASSERT_EQ(service.start().message(), "");
  service.stop();
  service.request(World{}, {}, FrameParams{}, c.callback());
  ASSERT_TRUE(c.wait(2));
  EXPECT_FALSE(c.results[1].ok);
}

TEST(FrameService, StopAnswersWhatIsStillQueued) {
  const Track track = test::load_gym();
  FrameService service(track);
  ASSERT_EQ(service.start().message(), "");
  Collector c;
  FrameParams p;
  p.width = 1920;
  p.height = 1080;
  for (int i = 0; i < 4; ++i) service.request(World{}, {}, p, c.callback());
  service.stop();
  EXPECT_EQ(c.results.size(), 4u);
}

}  // namespace
}  // namespace tunesim
