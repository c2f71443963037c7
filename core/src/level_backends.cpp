#include "hitask/core/level_backends.hpp"

#include <algorithm>
#include <string>

#include "hitask/core/block_splitting.hpp"
#include "hitask/core/error.hpp"

namespace hitask {

LevelBackends::LevelBackends(QpBackend& first, std::size_t level_count, bool split_blocks)
    : first_(&first) {
  for (std::size_t i = 1; i < level_count; ++i) {
    std::unique_ptr<QpBackend> fresh = first.fresh_instance();
    if (!fresh) {
      // All or nothing: a level with a backend of its own next to levels sharing one would mix
      // the two ways a backend's caches are kept.
      fresh_.clear();
      break;
    }
    fresh_.push_back(std::move(fresh));
  }
  per_level_ = fresh_.size() + 1 == level_count;
  by_level_.assign(level_count, first_);
  if (per_level_) {
    for (std::size_t i = 1; i < level_count; ++i)
      by_level_[i] = fresh_[i - 1].get();
  }
  if (split_blocks) {
    // One splitter per distinct backend: shared levels share their splitter too.
    for (std::size_t i = 0; i < (per_level_ ? level_count : std::min<std::size_t>(level_count, 1));
         ++i)
      split_.push_back(std::make_unique<BlockSplittingBackend>(*by_level_[i]));
    for (std::size_t i = 0; i < level_count; ++i)
      by_level_[i] = split_[per_level_ ? i : 0].get();
  }
}

void LevelBackends::setup(std::span<const QpDims> level_dims, QpDims shared_capacity,
                          const QpOptions& options) {
  if (level_dims.size() != by_level_.size()) {
    throw InvalidArgument("level backends: " + std::to_string(level_dims.size()) +
                          " level dims for " + std::to_string(by_level_.size()) + " levels");
  }
  if (!per_level_) {
    shared().setup(shared_capacity, options);
    return;
  }
  for (std::size_t i = 0; i < by_level_.size(); ++i)
    by_level_[i]->setup(level_dims[i], options);
}

void LevelBackends::setup(QpDims capacity, const QpOptions& options) {
  if (!per_level_) {
    shared().setup(capacity, options);
    return;
  }
  for (QpBackend* backend : by_level_)
    backend->setup(capacity, options);
}

}  // namespace hitask
