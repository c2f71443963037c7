#include "progress.hpp"

#include <unistd.h>

#include <algorithm>

namespace hitask::app {

Progress::Progress(double total, std::FILE* stream)
    : total_(total), stream_(stream), terminal_(isatty(fileno(stream)) != 0) {}

void Progress::update(double done) {
  const int percent =
      total_ > 0 ? std::clamp(static_cast<int>(100.0 * done / total_), 0, 100) : 100;
  if (percent == last_percent_)
    return;
  if (terminal_) {
    constexpr int kWidth = 40;
    const int filled = percent * kWidth / 100;
    std::fprintf(stream_, "\r[%.*s%*s] %3d%%", filled,
                 "========================================", kWidth - filled, "", percent);
    std::fflush(stream_);
  } else if (percent % 10 == 0) {
    std::fprintf(stream_, "progress: %d%%\n", percent);
  }
  last_percent_ = percent;
}

void Progress::finish() {
  update(total_);
  if (terminal_)
    std::fprintf(stream_, "\n");
}

}  // namespace hitask::app
