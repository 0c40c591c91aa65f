#include "util/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <filesystem>
#include <stdexcept>
#include <system_error>

namespace pray {
namespace {

[[noreturn]] void fail_errno(int err) {
  throw std::runtime_error(std::error_code(err, std::generic_category()).message());
}

}  // namespace

AtomicFile::AtomicFile(const std::string& final_path) : final_(final_path) {
  static std::atomic<unsigned> counter{0};
  // O_EXCL | O_NOFOLLOW: a name that exists (a symlink planted where the
  // name is predictable, another run's file) is never opened; the next
  // number is tried instead.
  for (int attempt = 0;; ++attempt) {
    temp_ = final_ + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(++counter);
    const int fd =
        ::open(temp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
    if (fd >= 0) {
      file_ = ::fdopen(fd, "wb");
      if (!file_) {
        const int err = errno;
        ::close(fd);
        ::unlink(temp_.c_str());
        fail_errno(err);
      }
      return;
    }
    if (errno != EEXIST || attempt >= 100) fail_errno(errno);
  }
}

AtomicFile::~AtomicFile() {
  if (file_) std::fclose(file_);
  if (!committed_) ::unlink(temp_.c_str());
}

void AtomicFile::write(const void* data, size_t n) {
  if (n > 0 && std::fwrite(data, 1, n, file_) != n) fail_errno(errno ? errno : EIO);
}

void AtomicFile::commit() {
  errno = 0;
  int err = 0;
  if (std::fflush(file_) != 0 || std::ferror(file_)) err = errno ? errno : EIO;
  if (err == 0 && ::fsync(fileno(file_)) != 0 && errno != EINVAL && errno != EROFS) err = errno;
  if (std::fclose(file_) != 0 && err == 0) err = errno ? errno : EIO;
  file_ = nullptr;
  if (err == 0 && std::rename(temp_.c_str(), final_.c_str()) != 0) err = errno;
  if (err != 0) fail_errno(err);
  committed_ = true;
  // The rename itself to disk: best effort (the data is already synced).
  const std::string dir = std::filesystem::path(final_).parent_path().string();
  const int dfd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

}  // namespace pray
