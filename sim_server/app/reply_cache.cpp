#include "sim_server/app/reply_cache.hpp"

namespace tunesim::app {

ReplyCache::Lookup ReplyCache::begin(const std::string& client_id, int64_t request_id, tunesim::reply_t* cached) {
  std::lock_guard<std::mutex> lock(mutex_);
  Key key{client_id, request_id};
  auto it = replies_.find(key);
  if (it != replies_.end()) {
    if (!it->second) return Lookup::Pending;
    if (cached) *cached = *it->second;
    return Lookup::Done;
  }
  replies_.emplace(key, std::nullopt);
  order_.push_back(std::move(key));
  while (order_.size() > kCapacity) {
    replies_.erase(order_.front());
    order_.pop_front();
  }
  return Lookup::New;
}

void ReplyCache::complete(const tunesim::reply_t& reply) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = replies_.find(Key{reply.client_id, reply.request_id});
  if (it != replies_.end()) it->second = reply;
}

size_t ReplyCache::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return replies_.size();
}

}  // namespace tunesim::app
