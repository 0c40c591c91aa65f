#include "util/log.h"

#include <cstdio>
#include <mutex>

#include "util/text_reader.h"

namespace pray {
namespace {
std::mutex g_mutex;
std::string g_prefix = "pray";
bool g_quiet = false;

// Every line printable (text::printable): one line, no control codes, even
// when the message quotes a file or a library that did not escape them.
void emit(const char* kind, const std::string& message) {
  const std::string line = text::printable(message);
  std::lock_guard<std::mutex> lock(g_mutex);
  std::fprintf(stderr, "%s: %s%s\n", g_prefix.c_str(), kind, line.c_str());
  std::fflush(stderr);
}
}  // namespace

void set_log_prefix(const std::string& prefix) {
  std::lock_guard<std::mutex> lock(g_mutex);
  g_prefix = prefix;
}
void set_log_quiet(bool quiet) {
  g_quiet = quiet;
}
void log_warning(const std::string& message) {
  emit("warning: ", message);
}
void log_error(const std::string& message) {
  emit("error: ", message);
}
void log_info(const std::string& message) {
  if (!g_quiet) emit("", message);
}

}  // namespace pray
