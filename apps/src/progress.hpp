// Progress of a long run: a bar redrawn in place on a terminal, plain lines otherwise.
#pragma once

#include <cstdio>

namespace hitask::app {

class Progress {
 public:
  explicit Progress(double total, std::FILE* stream = stderr);
  void update(double done);
  void finish();

 private:
  double total_;
  std::FILE* stream_;
  bool terminal_;
  int last_percent_ = -1;
};

}  // namespace hitask::app
