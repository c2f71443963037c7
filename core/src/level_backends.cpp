#include "hitask/core/level_backends.hpp"

#include <string>

#include "hitask/core/error.hpp"

namespace hitask {

LevelBackends::LevelBackends(QpBackend& first, std::size_t level_count) : first_(&first) {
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
}

void LevelBackends::setup(std::span<const QpDims> level_dims, QpDims shared_capacity,
                          const QpOptions& options) {
  if (level_dims.size() != by_level_.size()) {
    throw InvalidArgument("level backends: " + std::to_string(level_dims.size()) +
                          " level dims for " + std::to_string(by_level_.size()) + " levels");
  }
  if (!per_level_) {
    first_->setup(shared_capacity, options);
    return;
  }
  for (std::size_t i = 0; i < by_level_.size(); ++i)
    by_level_[i]->setup(level_dims[i], options);
}

void LevelBackends::setup(QpDims capacity, const QpOptions& options) {
  if (!per_level_) {
    first_->setup(capacity, options);
    return;
  }
  for (QpBackend* backend : by_level_)
    backend->setup(capacity, options);
}

}  // namespace hitask
