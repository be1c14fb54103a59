// tunesim-auth-bench: the cost of authenticating one message (HMAC-SHA256 via OpenSSL, see
// sim_server/transport/auth.hpp): signing and verifying an INPUT (the most frequent control
// message) and a STATE (the largest frequent server message), and the replay-window check the
// daemon adds. Google Benchmark; prints figures only. Target: well under 5 us per message.
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include <tunesim/input_t.hpp>
#include <tunesim/state_t.hpp>

#include "sim_server/transport/auth.hpp"
#include "sim_server/transport/lcm_codec.hpp"

namespace {

using namespace tunesim;

transport::AuthKey bench_key() {
  transport::AuthKey k;
  for (size_t i = 0; i < k.bytes.size(); ++i) k.bytes[i] = static_cast<uint8_t>(i * 7 + 1);
  return k;
}

std::vector<uint8_t> input_bytes() {
  tunesim::input_t in{};
  in.client_id = "tunesim-cli-12345";
  in.seq = 1;
  in.value_mask = 7;
  in.throttle = 0.5;
  return transport::encode_message(in);
}

std::vector<uint8_t> state_bytes() {
  tunesim::state_t s{};
  s.tick = 1000;
  return transport::encode_message(s);
}

void sign(benchmark::State& st, std::vector<uint8_t> bytes) {
  const transport::MessageAuth auth(bench_key());
  transport::AuthCounter counter;
  for (auto _ : st) {
    auth.sign(bytes.data(), bytes.size(), counter.next());
    benchmark::DoNotOptimize(bytes.data());
  }
  st.counters["bytes"] = static_cast<double>(bytes.size());
}

void verify(benchmark::State& st, std::vector<uint8_t> bytes) {
  const transport::MessageAuth auth(bench_key());
  auth.sign(bytes.data(), bytes.size(), transport::realtime_ns());
  for (auto _ : st) {
    const transport::AuthCheck c = auth.verify(bytes.data(), bytes.size());
    if (c != transport::AuthCheck::Ok) st.SkipWithError("verify failed");
    benchmark::DoNotOptimize(c);
  }
  st.counters["bytes"] = static_cast<double>(bytes.size());
}

// What the daemon does per INPUT: verify the tag, then the sender's replay window.
void verify_and_window(benchmark::State& st) {
  const transport::MessageAuth auth(bench_key());
  transport::ReplayWindow window;
  transport::AuthCounter counter;
  std::vector<uint8_t> bytes = input_bytes();
  auth.sign(bytes.data(), bytes.size(), transport::realtime_ns());
  const std::string sender = "INPUT/tunesim-cli-12345";
  for (auto _ : st) {  // a fresh counter per iteration, as from a real sender
    if (auth.verify(bytes.data(), bytes.size()) != transport::AuthCheck::Ok ||
        window.accept(sender, counter.next(), transport::realtime_ns()) != transport::AuthCheck::Ok)
      st.SkipWithError("rejected");
  }
}

BENCHMARK_CAPTURE(sign, input, input_bytes());
BENCHMARK_CAPTURE(verify, input, input_bytes());
BENCHMARK_CAPTURE(sign, state, state_bytes());
BENCHMARK_CAPTURE(verify, state, state_bytes());
BENCHMARK(verify_and_window);

}  // namespace

BENCHMARK_MAIN();
