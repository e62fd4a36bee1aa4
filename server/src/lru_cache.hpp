// Private: the last few immutable values read from disk (built maps, their point buffers,
// simulation results), shared without a copy. A finished job's files never change.
#pragma once

#include <cstddef>
#include <list>
#include <memory>
#include <mutex>
#include <string>
#include <utility>

namespace throwmap::server {

template <class T>
class LruCache {
 public:
  explicit LruCache(std::size_t capacity) : capacity_(capacity < 1 ? 1 : capacity) {}

  // The cached value, or load() (called without the lock held; it may throw) and keep it.
  template <class Load>
  std::shared_ptr<const T> get(const std::string& id, Load&& load) {
    {
      std::lock_guard lock(mutex_);
      for (auto it = entries_.begin(); it != entries_.end(); ++it)
        if (it->first == id) {
          entries_.splice(entries_.begin(), entries_, it);
          return it->second;
        }
    }
    std::shared_ptr<const T> value = load();
    std::lock_guard lock(mutex_);
    entries_.emplace_front(id, value);
    if (entries_.size() > capacity_) entries_.pop_back();
    return value;
  }

  // The cached value, or null: nothing is loaded.
  std::shared_ptr<const T> find(const std::string& id) {
    std::lock_guard lock(mutex_);
    for (auto it = entries_.begin(); it != entries_.end(); ++it)
      if (it->first == id) {
        entries_.splice(entries_.begin(), entries_, it);
        return it->second;
      }
    return nullptr;
  }

  void forget(const std::string& id) {
    std::lock_guard lock(mutex_);
    entries_.remove_if([&](const auto& e) { return e.first == id; });
  }

 private:
  std::size_t capacity_;
  std::mutex mutex_;
  std::list<std::pair<std::string, std::shared_ptr<const T>>> entries_;
};

}  // namespace throwmap::server
