// tunesim-dds-codec-bench: the CPU cost the typed DDS topics add per message: LCM bytes -> DDS
// sample (schema check, then the generated table's walk; what DdsBus::publish does before
// dds_write) and sample -> LCM bytes (what the receive thread does after dds_take), for an INPUT
// (the most frequent control message) and a STATE (the largest frequent server message, 5
// clamps). Google Benchmark; prints figures only.
#include <benchmark/benchmark.h>
#include <dds/dds.h>

#include <string>
#include <vector>

#include <tunesim/input_t.hpp>
#include <tunesim/state_t.hpp>

#include "sim_server/transport/dds_sample_codec.hpp"
#include "sim_server/transport/lcm_codec.hpp"

namespace {

using namespace tunesim;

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
  for (const char* n : {"suspension_damper", "compressed_damper", "tyre_contact_damper", "tyre_longitudinal_slope",
                        "tyre_lateral_slope"}) {
    s.clamp_names.push_back(n);
    s.clamp_ticks.push_back(1);
    s.clamp_requested_n_s_per_m.push_back(1e6);
    s.clamp_allowed_n_s_per_m.push_back(5e5);
  }
  s.clamp_count = 5;
  return transport::encode_message(s);
}

void ToSample(benchmark::State& st, const char* channel, std::vector<uint8_t> bytes) {
  const transport::DdsType& type = *transport::dds_type_for_channel(channel);
  void* sample = dds_alloc(type.sample_size);
  for (auto _ : st) {
    const bool ok = transport::dds_sample_from_lcm(type, bytes.data(), bytes.size(), sample).ok();
    benchmark::DoNotOptimize(ok);
    transport::dds_free_sample_contents(type, sample);
  }
  dds_free(sample);
  st.SetLabel(std::to_string(bytes.size()) + " bytes");
}

void ToLcm(benchmark::State& st, const char* channel, std::vector<uint8_t> bytes) {
  const transport::DdsType& type = *transport::dds_type_for_channel(channel);
  void* sample = dds_alloc(type.sample_size);
  (void)transport::dds_sample_from_lcm(type, bytes.data(), bytes.size(), sample);
  std::vector<uint8_t> out;
  for (auto _ : st) {
    transport::dds_sample_to_lcm(type, sample, &out);
    benchmark::DoNotOptimize(out.data());
  }
  transport::dds_free_sample_contents(type, sample);
  dds_free(sample);
  st.SetLabel(std::to_string(bytes.size()) + " bytes");
}

BENCHMARK_CAPTURE(ToSample, input, "TUNESIM/sim/INPUT", input_bytes());
BENCHMARK_CAPTURE(ToLcm, input, "TUNESIM/sim/INPUT", input_bytes());
BENCHMARK_CAPTURE(ToSample, state, "TUNESIM/sim/STATE", state_bytes());
BENCHMARK_CAPTURE(ToLcm, state, "TUNESIM/sim/STATE", state_bytes());

}  // namespace

BENCHMARK_MAIN();
