#include "clients/mcap/mcap_log.hpp"

#include <fcntl.h>
#include <openssl/evp.h>
#include <stdio.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>

#include <mcap/writer.hpp>

#include "clients/mcap/lcm_json_schema.hpp"

namespace tunesim::mcap_log {

using ojson = nlohmann::ordered_json;

// The file the writer writes to, remembering the first failed write (mcap's FileWriter
// ignores them), so close() reports a full disk instead of leaving a silently short file.
class CheckedFile final : public mcap::IWritable {
 public:
  explicit CheckedFile(std::FILE* f) : file_(f) {}
  ~CheckedFile() override {
    if (file_) std::fclose(file_);
  }
  void handleWrite(const std::byte* data, uint64_t size) override {
    if (std::fwrite(data, 1, size, file_) != size && error_.empty()) error_ = std::strerror(errno);
    size_ += size;
  }
  void end() override {
    if (std::fflush(file_) != 0 && error_.empty()) error_ = std::strerror(errno);
    if (::fsync(::fileno(file_)) != 0 && error_.empty()) error_ = std::strerror(errno);
    if (std::fclose(file_) != 0 && error_.empty()) error_ = std::strerror(errno);
    file_ = nullptr;
  }
  void flush() override { std::fflush(file_); }
  uint64_t size() const override { return size_; }
  const std::string& error() const { return error_; }

 private:
  std::FILE* file_;
  uint64_t size_ = 0;
  std::string error_;
};

namespace {

std::string base64(const std::vector<uint8_t>& bytes) {
  std::string out(4 * ((bytes.size() + 2) / 3) + 1, '\0');
  const int n = EVP_EncodeBlock(reinterpret_cast<unsigned char*>(out.data()), bytes.data(), static_cast<int>(bytes.size()));
  out.resize(n > 0 ? static_cast<size_t>(n) : 0);
  return out;
}

std::string dir_of(const std::string& path) {
  const size_t slash = path.rfind('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

}  // namespace

uint64_t sim_time_ns(uint64_t tick, double tick_dt_s) {
  return tick * static_cast<uint64_t>(std::llround(tick_dt_s * 1e9));
}

ojson compressed_image_schema() {
  return ojson{{"$schema", "https://json-schema.org/draft/2020-12/schema"},
               {"title", "foxglove.CompressedImage"},
               {"description", "A compressed image"},
               {"type", "object"},
               {"properties",
                {{"timestamp",
                  {{"type", "object"},
                   {"title", "time"},
                   {"properties",
                    {{"sec", {{"type", "integer"}, {"minimum", 0}}},
                     {"nsec", {{"type", "integer"}, {"minimum", 0}, {"maximum", 999999999}}}}},
                   {"description", "Timestamp of image"}}},
                 {"frame_id", {{"type", "string"}, {"description", "Frame of reference for the image"}}},
                 {"data", {{"type", "string"}, {"contentEncoding", "base64"}, {"description", "Compressed image data"}}},
                 {"format", {{"type", "string"}, {"description", "Image format"}}}}},
               {"required", {"timestamp", "frame_id", "data", "format"}}};
}

McapLog::McapLog() : schema_(msgs::tunesim_schema()) {}

McapLog::~McapLog() {
  if (open_) {
    writer_->terminate();
    ::unlink(temp_path_.c_str());
  }
}

Result<void> McapLog::open(const std::string& field, const std::string& path, bool overwrite) {
  field_ = field;
  path_ = path;
  overwrite_ = overwrite;
  const std::string what = field + " = '" + path + "'";
  // Every refusal names the option (field) and the path (value).
  const auto fail = [&](const std::string& why) { return Error{what + why, field, path, ""}; };
  if (path.empty() || path.back() == '/') return fail(": not a file name");
  struct stat st {};
  if (::lstat(path.c_str(), &st) == 0) {
    if (S_ISDIR(st.st_mode)) return fail(" is a directory");
    if (!overwrite) return fail(" already exists (pass --overwrite to replace it)");
  }
  const std::string dir = dir_of(path);
  const std::string base = path.substr(path.rfind('/') == std::string::npos ? 0 : path.rfind('/') + 1);
  temp_path_ = dir + "/." + base + "." + std::to_string(::getpid()) + ".tmp";
  const int fd = ::open(temp_path_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (fd < 0) return fail(": cannot create a file in '" + dir + "': " + std::strerror(errno));
  std::FILE* f = ::fdopen(fd, "wb");
  if (!f) {
    ::close(fd);
    ::unlink(temp_path_.c_str());
    return fail(": " + std::string(std::strerror(errno)));
  }
  file_ = std::make_unique<CheckedFile>(f);
  mcap::McapWriterOptions options("");
  options.library = "tunesim (libmcap " MCAP_LIBRARY_VERSION ")";
  options.compression = mcap::Compression::Zstd;
  writer_ = std::make_unique<mcap::McapWriter>();
  writer_->open(*file_, options);
  open_ = true;
  return {};
}

int McapLog::lcm_channel(const std::string& topic, const std::string& lcm_type) {
  const msgs::LcmStruct* st = schema_.find(lcm_type);
  if (!open_ || !st) return -1;
  auto it = schema_ids_.find(st->full_name);
  if (it == schema_ids_.end()) {
    mcap::Schema s(st->full_name, "jsonschema", lcm_json_schema(schema_, st->full_name).dump());
    writer_->addSchema(s);
    it = schema_ids_.emplace(st->full_name, s.id).first;
  }
  mcap::Channel c(topic, "json", it->second);
  writer_->addChannel(c);
  channels_.push_back({c.id, st->full_name, 0});
  return static_cast<int>(channels_.size() - 1);
}

int McapLog::image_channel(const std::string& topic) {
  if (!open_) return -1;
  const std::string name = "foxglove.CompressedImage";
  auto it = schema_ids_.find(name);
  if (it == schema_ids_.end()) {
    mcap::Schema s(name, "jsonschema", compressed_image_schema().dump());
    writer_->addSchema(s);
    it = schema_ids_.emplace(name, s.id).first;
  }
  mcap::Channel c(topic, "json", it->second);
  writer_->addChannel(c);
  channels_.push_back({c.id, "", 0});
  return static_cast<int>(channels_.size() - 1);
}

void McapLog::metadata(const std::string& name, const std::map<std::string, std::string>& values) {
  if (!open_) return;
  mcap::Metadata m;
  m.name = name;
  for (const auto& [k, v] : values) m.metadata[k] = v;
  (void)writer_->write(m);  // a failed write of the file shows in close()
}

Result<void> McapLog::write_lcm(int channel, const uint8_t* data, size_t size, uint64_t time_ns) {
  if (!open_ || channel < 0 || static_cast<size_t>(channel) >= channels_.size()) return error("no such channel");
  ojson j;
  std::string type;
  if (auto r = lcm_message_json(schema_, data, size, j, &type); !r) return r;
  if (type != channels_[static_cast<size_t>(channel)].lcm_type)
    return error("a " + type + " on a channel of " + channels_[static_cast<size_t>(channel)].lcm_type);
  return write_json(channel, j, time_ns);
}

Result<void> McapLog::write_json(int channel, const ojson& message, uint64_t time_ns) {
  if (!open_ || channel < 0 || static_cast<size_t>(channel) >= channels_.size()) return error("no such channel");
  Channel& c = channels_[static_cast<size_t>(channel)];
  // Strings from the bus may hold any bytes: invalid UTF-8 becomes U+FFFD instead of throwing.
  const std::string text = message.dump(-1, ' ', false, ojson::error_handler_t::replace);
  mcap::Message m;
  m.channelId = c.id;
  m.sequence = c.sequence++;
  m.logTime = time_ns;
  m.publishTime = time_ns;
  m.data = reinterpret_cast<const std::byte*>(text.data());
  m.dataSize = text.size();
  if (auto s = writer_->write(m); !s.ok()) return Error{field_ + " = '" + path_ + "': " + s.message, field_, path_, ""};
  return {};
}

Result<void> McapLog::write_png(int channel, const std::vector<uint8_t>& png, uint64_t time_ns,
                               const std::string& frame_id) {
  ojson j = {{"timestamp", {{"sec", time_ns / 1000000000ull}, {"nsec", time_ns % 1000000000ull}}},
             {"frame_id", frame_id},
             {"data", base64(png)},
             {"format", "png"}};
  return write_json(channel, j, time_ns);
}

Result<void> McapLog::close() {
  if (!open_) return Error{field_ + " = '" + path_ + "': not open", field_, path_, ""};
  writer_->close();  // summary, footer; calls file_->end()
  open_ = false;
  const std::string what = field_ + " = '" + path_ + "'";
  if (!file_->error().empty()) {
    ::unlink(temp_path_.c_str());
    return Error{what + ": write failed: " + file_->error(), field_, path_, ""};
  }
  const int rc = overwrite_ ? ::rename(temp_path_.c_str(), path_.c_str())
                            : ::renameat2(AT_FDCWD, temp_path_.c_str(), AT_FDCWD, path_.c_str(), RENAME_NOREPLACE);
  if (rc != 0) {
    const int e = errno;
    ::unlink(temp_path_.c_str());
    return Error{what + (e == EEXIST ? " appeared while writing (pass --overwrite to replace it)" : ": " + std::string(std::strerror(e))),
                 field_, path_, ""};
  }
  return {};
}

uint64_t McapLog::messages(int channel) const {
  if (channel < 0 || static_cast<size_t>(channel) >= channels_.size()) return 0;
  return channels_[static_cast<size_t>(channel)].sequence;
}

uint64_t McapLog::total_messages() const {
  uint64_t n = 0;
  for (const Channel& c : channels_) n += c.sequence;
  return n;
}

}  // namespace tunesim::mcap_log
