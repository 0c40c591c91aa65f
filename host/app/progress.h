// host/app/progress.h — a progress bar for multi-frame work, on a TTY only.
#pragma once

#include <unistd.h>

#include <cstdio>
#include <string>

namespace pray {

class ProgressBar {
 public:
  ProgressBar(int total, bool enabled)
      : total_(total), enabled_(enabled && total > 1 && ::isatty(2)) {}
  void update(int done, const std::string& note) {
    if (!enabled_) return;
    const int width = 30;
    const int filled = total_ > 0 ? width * done / total_ : width;
    std::fprintf(stderr, "\r[%s%s] %d/%d %s   ", std::string(size_t(filled), '#').c_str(),
                 std::string(size_t(width - filled), ' ').c_str(), done, total_, note.c_str());
    std::fflush(stderr);
  }
  void finish() {
    if (enabled_) std::fprintf(stderr, "\n");
  }

 private:
  int total_;
  bool enabled_;
};

}  // namespace pray
