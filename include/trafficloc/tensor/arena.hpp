#pragma once
// A per-step memory arena: while an Arena is alive, tensors allocated on its backend (on this
// thread) take their buffers from it, and a buffer whose last tensor is gone goes back to it
// for the next allocation of the same size class. Create one outside the training or
// inference loop: from the second step on, intermediates reuse the first step's memory.
// Reuse is safe with queued Vulkan work: the runtime orders accesses to the same memory.
#include <cstddef>
#include <memory>

#include "trafficloc/core/backend.hpp"

namespace trafficloc::tensor {

struct ArenaPool;

class Arena {
 public:
  explicit Arena(Backend& backend);
  ~Arena();
  Arena(const Arena&) = delete;
  Arena& operator=(const Arena&) = delete;

  std::size_t allocations() const;  // buffers handed out
  std::size_t reuses() const;       // of which came from the free lists
  std::size_t cached_bytes() const; // held in the free lists now

  // The buffer for `bytes` from the innermost arena of `backend` on this thread, or a fresh
  // one from the backend when there is none.
  static BufferPtr allocate(Backend& backend, std::size_t bytes);

 private:
  std::shared_ptr<ArenaPool> pool_;
  Arena* previous_;
};

}  // namespace trafficloc::tensor
