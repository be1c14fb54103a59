// RenderProcess with the real tunesim-renderer: the same bytes as an in-process FrameService for
// the same world, a killed renderer answered with an error and replaced; with a renderer that
// misbehaves (tests/unit/render/fake_renderer.py): every invalid result is refused, counted,
// answered with an error, and the renderer restarted, within a bounded number of restarts.
#include "sim_server/render/render_process.hpp"

#include <signal.h>
#include <stdlib.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <fstream>
#include <future>
#include <mutex>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>

#include "render_fixture.hpp"

namespace tunesim {
namespace {

using namespace std::chrono_literals;

std::string gym_toml() {
  std::ifstream f(std::string(TUNESIM_SOURCE_DIR) + "/data/tracks/gym.toml");
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

RenderProcessOptions real_renderer() {
  RenderProcessOptions o;
  o.program = std::string(TUNESIM_BIN_DIR) + "/tunesim-renderer";
  o.track_toml = gym_toml();
  o.track_origin = "gym.toml";
  return o;
}

// The result of one request, waited for.
template <class Source>
FrameResult render_one(Source& s, const World& w, const FrameParams& p, std::chrono::seconds timeout = 60s) {
  auto promise = std::make_shared<std::promise<FrameResult>>();
  auto future = promise->get_future();
  s.request(w, FrameOverlay{}, p, [promise](FrameResult r) { promise->set_value(std::move(r)); });
  if (future.wait_for(timeout) != std::future_status::ready) {
    ADD_FAILURE() << "no result within " << timeout.count() << " s";
    return {};
  }
  return future.get();
}

TEST(RenderProcess, FramesFromTheChildAreByteForByteThoseOfAnInProcessRenderer) {
  const Track track = test::load_gym();
  const World w = test::driven_world(track, 2000);
  RenderProcess child(real_renderer());
  ASSERT_EQ(child.start().message(), "");
  EXPECT_GT(child.stats().pid, 0);
  FrameService local(track);
  ASSERT_EQ(local.start().message(), "");
  for (FrameFormat format : {FrameFormat::Png, FrameFormat::RawRgba}) {
    FrameParams p;
    p.format = format;
    p.legend = true;
    const FrameResult a = render_one(child, w, p);
    const FrameResult b = render_one(local, w, p);
    ASSERT_TRUE(a.ok) << a.error;
    ASSERT_TRUE(b.ok) << b.error;
    EXPECT_EQ(a.tick, 2000u);
    EXPECT_EQ(a.width, 640);
    EXPECT_EQ(a.format, format);
    EXPECT_TRUE(a.bytes == b.bytes) << "child and in-process frames differ (" << a.bytes.size() << " vs "
                                    << b.bytes.size() << " bytes)";
  }
  EXPECT_EQ(child.stats().frames, 2);
  EXPECT_EQ(child.stats().invalid_results, 0);
}

TEST(RenderProcess, AKilledChildFailsWhatItHeldAndIsReplaced) {
  const Track track = test::load_gym();
  const World w = test::driven_world(track, 100);
  std::atomic<int> warnings{0};
  RenderProcessOptions o = real_renderer();
  o.on_warning = [&](const std::string&) { ++warnings; };
  RenderProcess child(o);
  ASSERT_EQ(child.start().message(), "");
  ASSERT_TRUE(render_one(child, w, FrameParams{}).ok);
  const int first = child.stats().pid;
  ASSERT_EQ(::kill(first, SIGSTOP), 0);  // holds the next request
  auto promise = std::make_shared<std::promise<FrameResult>>();
  auto held = promise->get_future();
  child.request(w, FrameOverlay{}, FrameParams{}, [promise](FrameResult r) { promise->set_value(std::move(r)); });
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(child.queue_depth(), 1u);
  ASSERT_EQ(::kill(first, SIGKILL), 0);
  ASSERT_EQ(held.wait_for(10s), std::future_status::ready);
  const FrameResult r = held.get();
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("renderer process was killed by signal 9"), std::string::npos) << r.error;
  EXPECT_GE(warnings.load(), 1);
  // Replaced: a later request is rendered by a new child.
  FrameResult next;
  for (int i = 0; i < 100 && !next.ok; ++i) {
    next = render_one(child, w, FrameParams{});
    if (!next.ok) std::this_thread::sleep_for(100ms);
  }
  EXPECT_TRUE(next.ok) << next.error;
  EXPECT_EQ(child.stats().starts, 2);
  EXPECT_NE(child.stats().pid, first);
}

class MisbehavingRenderer : public ::testing::TestWithParam<const char*> {};

TEST_P(MisbehavingRenderer, EveryBadResultIsRefusedCountedAndTheChildRestartedAFewTimesAtMost) {
  ::setenv("TUNESIM_FAKE_RENDERER_MODE", GetParam(), 1);
  const Track track = test::load_gym();
  const World w = test::driven_world(track, 10);
  std::atomic<int> invalid{0};
  RenderProcessOptions o;
  o.program = std::string(TUNESIM_SOURCE_DIR) + "/tests/unit/render/fake_renderer.py";
  o.track_toml = "unused";
  o.max_restarts = 2;
  o.on_invalid_result = [&](const std::string&) { ++invalid; };
  RenderProcess child(o);
  ASSERT_EQ(child.start().message(), "");
  // Each request is answered with an error; the child is replaced after each, until the
  // restarts are used up: then requests are answered at once with the reason.
  FrameParams p;
  p.format = FrameFormat::RawRgba;
  std::string last_error;
  for (int i = 0; i < 80; ++i) {
    const FrameResult r = render_one(child, w, p, 20s);
    EXPECT_FALSE(r.ok);
    EXPECT_EQ(r.bytes.size(), 0u);
    last_error = r.error;
    if (last_error.find("frames stay off") != std::string::npos) break;
    std::this_thread::sleep_for(150ms);
  }
  EXPECT_NE(last_error.find("failed 3 times in a row"), std::string::npos) << last_error;
  const RenderProcessStats s = child.stats();
  EXPECT_EQ(s.starts, 3);  // the first and two restarts
  EXPECT_EQ(s.exits, 3);
  EXPECT_EQ(s.frames, 0);
  if (std::string(GetParam()) == "exit") {
    EXPECT_EQ(s.invalid_results, 0);
  } else {
    EXPECT_GE(s.invalid_results, 1);
    EXPECT_EQ(invalid.load(), s.invalid_results);
  }
  child.stop();
  ::unsetenv("TUNESIM_FAKE_RENDERER_MODE");
}

INSTANTIATE_TEST_SUITE_P(Modes, MisbehavingRenderer, ::testing::Values("wrong-size", "unknown-id", "garbage", "exit"));

TEST(RenderProcess, AMissingProgramIsAClearStartError) {
  RenderProcessOptions o = real_renderer();
  o.program = "/nonexistent/tunesim-renderer";
  RenderProcess child(o);
  const auto started = child.start();
  ASSERT_FALSE(started);
  EXPECT_NE(started.error().message.find("'/nonexistent/tunesim-renderer' is not an executable file"), std::string::npos);
  EXPECT_EQ(started.error().field, "program");
  EXPECT_EQ(started.error().value, "/nonexistent/tunesim-renderer");
  const FrameResult r = render_one(child, World{}, FrameParams{});
  EXPECT_NE(r.error.find("not running"), std::string::npos);
}

}  // namespace
}  // namespace tunesim
