#include "trafficloc/tensor/arena.hpp"

#include <bit>
#include <map>
#include <mutex>
#include <vector>

namespace trafficloc::tensor {

struct ArenaPool {
  Backend* backend = nullptr;
  std::mutex mutex;
  std::map<std::size_t, std::vector<BufferPtr>> free;
  std::size_t allocations = 0, reuses = 0, cached = 0;
};

namespace {

thread_local Arena* g_innermost = nullptr;

// Size classes with at most 25 % waste: four steps per power of two.
std::size_t size_class(std::size_t bytes) {
  if (bytes <= 256) return 256;
  const int lg = std::bit_width(bytes - 1) - 1;  // 2^lg < bytes <= 2^(lg+1)
  const std::size_t step = std::size_t(1) << (lg - 2);
  return (bytes + step - 1) / step * step;
}

}  // namespace

Arena::Arena(Backend& backend) : pool_(std::make_shared<ArenaPool>()), previous_(g_innermost) {
  pool_->backend = &backend;
  g_innermost = this;
}

Arena::~Arena() {
  g_innermost = previous_;
  std::lock_guard<std::mutex> lock(pool_->mutex);
  pool_->free.clear();
  pool_->cached = 0;
  pool_->backend = nullptr;  // buffers released later go back to the backend
}

std::size_t Arena::allocations() const { return pool_->allocations; }
std::size_t Arena::reuses() const { return pool_->reuses; }
std::size_t Arena::cached_bytes() const { return pool_->cached; }

BufferPtr Arena::allocate(Backend& backend, std::size_t bytes) {
  Arena* a = g_innermost;
  while (a && a->pool_->backend != &backend) a = a->previous_;
  if (!a) return backend.allocate(bytes);
  std::shared_ptr<ArenaPool> pool = a->pool_;
  const std::size_t cls = size_class(bytes);
  BufferPtr raw;
  {
    std::lock_guard<std::mutex> lock(pool->mutex);
    ++pool->allocations;
    auto it = pool->free.find(cls);
    if (it != pool->free.end() && !it->second.empty()) {
      raw = std::move(it->second.back());
      it->second.pop_back();
      pool->cached -= cls;
      ++pool->reuses;
    }
  }
  if (!raw) raw = backend.allocate(cls);
  // The handle returns the buffer to the pool when the last tensor drops it; the backend's
  // own references (queued work) keep `raw` alive independently.
  std::weak_ptr<ArenaPool> weak = pool;
  Buffer* p = raw.get();
  return BufferPtr(p, [weak, raw, cls](Buffer*) mutable {
    if (auto pl = weak.lock()) {
      std::lock_guard<std::mutex> lock(pl->mutex);
      if (pl->backend) {
        pl->free[cls].push_back(std::move(raw));
        pl->cached += cls;
      }
    }
  });
}

}  // namespace trafficloc::tensor
