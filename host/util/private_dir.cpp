#include "util/private_dir.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <system_error>

namespace pray {
namespace {

// The folders made by mkdtemp, removed when the process exits.
std::mutex g_mutex;
std::vector<std::string>& temporary_dirs() {
  static std::vector<std::string> dirs;
  return dirs;
}
void remove_temporary_dirs() {
  std::lock_guard<std::mutex> lock(g_mutex);
  for (const auto& d : temporary_dirs()) {
    std::error_code ec;
    std::filesystem::remove_all(d, ec);
  }
}

}  // namespace

std::string make_private_dir(const std::string& path) {
  namespace fs = std::filesystem;
  if (path.empty()) return "an empty path";
  const fs::path p(path);
  std::error_code ec;
  if (p.has_parent_path()) fs::create_directories(p.parent_path(), ec);
  // mkdir with 0700 (the umask can only take bits away); EEXIST: check it.
  if (::mkdir(path.c_str(), 0700) != 0 && errno != EEXIST) return std::strerror(errno);
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0) return std::strerror(errno);
  if (S_ISLNK(st.st_mode)) return "a symbolic link";
  if (!S_ISDIR(st.st_mode)) return "not a directory";
  if (st.st_uid != ::getuid()) return "owned by uid " + std::to_string(st.st_uid);
  if (st.st_mode & (S_IWGRP | S_IWOTH)) return "writable by others";
  if (::access(path.c_str(), W_OK | X_OK) != 0) return std::strerror(errno);
  return "";
}

std::string choose_private_dir(const std::vector<std::string>& candidates, const std::string& temp,
                               std::vector<std::string>* refused) {
  for (const auto& dir : candidates) {
    const std::string why = make_private_dir(dir);
    if (why.empty()) return dir;
    if (refused) refused->push_back(dir + ": " + why);
  }
  std::string pattern = temp + "/pray-XXXXXX";
  if (!::mkdtemp(pattern.data())) return "";
  std::lock_guard<std::mutex> lock(g_mutex);
  if (temporary_dirs().empty()) std::atexit(remove_temporary_dirs);
  temporary_dirs().push_back(pattern);
  return pattern;
}

}  // namespace pray
