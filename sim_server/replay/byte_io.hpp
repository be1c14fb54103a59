#pragma once
// Little-endian byte writer / bounds-checked reader for replay file chunks. The reader never
// reads past its end: a failed read sets an error naming the absolute file offset and field
// (the first failure sticks; failure() is it as an Error with that field).
#include <cstdint>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "sim_server/util/result.hpp"

namespace tunesim {

class ByteWriter {
 public:
  explicit ByteWriter(std::vector<uint8_t>& out) : out_(out) {}
  template <class T>
  void put(T v) {
    uint8_t b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    out_.insert(out_.end(), b, b + sizeof(T));
  }
  void bytes(const uint8_t* p, size_t n) { out_.insert(out_.end(), p, p + n); }
  void str(const std::string& s) {
    put<uint32_t>(static_cast<uint32_t>(s.size()));
    bytes(reinterpret_cast<const uint8_t*>(s.data()), s.size());
  }

 private:
  std::vector<uint8_t>& out_;
};

class ByteReader {
 public:
  // file_offset: where data[0] is in the file (for error messages).
  ByteReader(const uint8_t* data, size_t size, uint64_t file_offset) : p_(data), n_(size), base_(file_offset) {}
  template <class T>
  bool get(T& v, const char* field) {
    if (!need(sizeof(T), field)) return false;
    std::memcpy(&v, p_ + pos_, sizeof(T));
    pos_ += sizeof(T);
    return true;
  }
  const uint8_t* take(size_t n, const char* field) {
    if (!need(n, field)) return nullptr;
    const uint8_t* r = p_ + pos_;
    pos_ += n;
    return r;
  }
  bool str(std::string& s, const char* field, uint32_t max_len = 1u << 26) {
    uint32_t len;
    if (!get(len, field)) return false;
    if (len > max_len) {
      fail(field, "length " + std::to_string(len) + " exceeds " + std::to_string(max_len), std::to_string(len),
           "[0, " + std::to_string(max_len) + "]");
      return false;
    }
    const uint8_t* b = take(len, field);
    if (!b) return false;
    s.assign(reinterpret_cast<const char*>(b), len);
    return true;
  }
  void fail(const char* field, const std::string& why, std::string value = {}, std::string range = {}) {
    if (!error_.empty()) return;
    error_ = "offset " + std::to_string(base_ + pos_) + ": " + field + ": " + why;
    failure_ = Error{error_, field, std::move(value), std::move(range)};
  }
  uint64_t offset() const { return base_ + pos_; }
  size_t remaining() const { return n_ - pos_; }
  const std::string& error() const { return error_; }
  const Error& failure() const { return failure_; }

 private:
  bool need(size_t n, const char* field) {
    if (pos_ + n <= n_) return true;
    fail(field, "needs " + std::to_string(n) + " bytes, chunk has " + std::to_string(n_ - pos_) + " left",
         std::to_string(n_ - pos_) + " bytes left", "at least " + std::to_string(n) + " bytes");
    return false;
  }
  const uint8_t* p_;
  size_t n_;
  size_t pos_ = 0;
  uint64_t base_;
  std::string error_;
  Error failure_;
};

}  // namespace tunesim
