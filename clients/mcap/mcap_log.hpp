#pragma once
// An MCAP file of tunesim messages: one channel per topic, message encoding "json" with a
// "jsonschema" schema per LCM type (lcm_json_schema.hpp), or foxglove.CompressedImage for
// frames. Log and publish times are simulation time in ns (sim_time_ns). Written through the
// vendored foxglove/mcap writer (zstd chunks, summary and message indexes) into a temporary
// file beside the output, renamed over it by close(), so a reader never sees half a file.
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "msgs/lcm_schema.hpp"
#include "sim_server/util/result.hpp"

namespace mcap {
class McapWriter;
}

namespace tunesim::mcap_log {

class CheckedFile;

// Simulation time of a tick in ns: tick * round(dt_s * 1e9), exact for the dt values the
// daemon accepts (whole nanoseconds).
uint64_t sim_time_ns(uint64_t tick, double tick_dt_s);

// JSON Schema of foxglove.CompressedImage (timestamp, frame_id, data in base64, format).
nlohmann::ordered_json compressed_image_schema();

class McapLog {
 public:
  McapLog();
  ~McapLog();  // without close(): the temporary file is removed, the output left untouched
  McapLog(const McapLog&) = delete;
  McapLog& operator=(const McapLog&) = delete;

  // Creates the temporary file. An existing output is refused unless overwrite. The error
  // names the option (field), the path and the cause.
  Result<void> open(const std::string& field, const std::string& path, bool overwrite);
  // A channel for messages of an LCM type (its schema is written once per type). -1 when the
  // type is unknown.
  int lcm_channel(const std::string& topic, const std::string& lcm_type);
  int image_channel(const std::string& topic);
  // A metadata record (shown by Foxglove and `mcap info`).
  void metadata(const std::string& name, const std::map<std::string, std::string>& values);

  // Encoded LCM bytes of the channel's type, written as JSON. Error names what is wrong.
  Result<void> write_lcm(int channel, const uint8_t* data, size_t size, uint64_t time_ns);
  Result<void> write_json(int channel, const nlohmann::ordered_json& message, uint64_t time_ns);
  // PNG bytes as a foxglove.CompressedImage.
  Result<void> write_png(int channel, const std::vector<uint8_t>& png, uint64_t time_ns, const std::string& frame_id);

  // Finishes the file (summary, footer) and renames it to the output. Error names the path.
  Result<void> close();
  uint64_t messages(int channel) const;
  uint64_t total_messages() const;
  const std::string& path() const { return path_; }

 private:
  struct Channel {
    uint16_t id = 0;
    std::string lcm_type;  // empty for images
    uint32_t sequence = 0;
  };
  const msgs::LcmSchema& schema_;
  std::unique_ptr<CheckedFile> file_;
  std::unique_ptr<mcap::McapWriter> writer_;
  std::map<std::string, uint16_t> schema_ids_;  // by schema name
  std::vector<Channel> channels_;
  std::string field_, path_, temp_path_;
  bool overwrite_ = false, open_ = false;
};

}  // namespace tunesim::mcap_log
