#include "neighbour_list.h"

#include <omp.h>

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>

namespace sph {

void NeighbourList::Writer::grow(std::size_t need) {
  // At least the share of a full neighbourhood's lists (about 40 entries a particle at h = 2 d)
  // that this writer is likely to hold, so that the first sub-step does not grow it many times.
  const std::size_t capacity = std::max({need, 2 * capacity_, std::size_t(share_hint_)});
  auto grown = std::make_unique_for_overwrite<std::uint32_t[]>(capacity);
  if (used_ > 0) std::memcpy(grown.get(), storage_.get(), used_ * sizeof(std::uint32_t));
  storage_ = std::move(grown);
  capacity_ = capacity;
}

void NeighbourList::start(std::uint32_t fluid, std::uint32_t ghosts, int threads) {
  if (threads < 1 || threads > 255)
    throw std::invalid_argument("NeighbourList::start: " + std::to_string(threads) +
                                " threads (1 to 255 are supported)");
  fluid_ = fluid;
  ghosts_ = ghosts;
  current_ = false;
  count_.resize(fluid);
  offset_.resize(fluid);
  thread_.resize(fluid);
  if (writers_.size() < std::size_t(threads)) writers_.resize(std::size_t(threads));
  for (std::size_t t = 0; t < writers_.size(); ++t) {
    Writer& w = writers_[t];
    w.used_ = 0;
    w.share_hint_ = std::size_t(fluid) / std::size_t(threads) * 48 + 1024;
    w.dummy_ = dummy();
    w.thread_index_ = std::uint8_t(t);
    w.offset_ = offset_.data();
    w.count_ = count_.data();
    w.thread_ = thread_.data();
  }
}

void NeighbourList::finish() {
  base_.resize(writers_.size());
  for (std::size_t t = 0; t < writers_.size(); ++t) base_[t] = writers_[t].storage_.get();
  current_ = true;
}

std::size_t NeighbourList::pair_count() const {
  std::size_t total = 0;
  for (std::uint32_t c : count_) total += c;
  return total;
}

}  // namespace sph
