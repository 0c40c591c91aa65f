#include "util/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <system_error>

namespace pray {
namespace {

[[noreturn]] void fail_errno(int err) {
  throw std::runtime_error(std::error_code(err, std::generic_category()).message());
}

bool is_device_or_fifo(const struct stat& st) {
  return S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode);
}

}  // namespace

void AtomicFile::open_in_place() {
  // O_NONBLOCK: a FIFO that no process reads is an error now, not a wait
  // for ever; no O_CREAT, no O_TRUNC: only what is there is written.
  const int fd = ::open(final_.c_str(), O_WRONLY | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    if (errno == ENXIO) throw std::runtime_error("a FIFO that no process reads");
    fail_errno(errno);
  }
  struct stat st {};
  const int flags = ::fcntl(fd, F_GETFL);
  if (::fstat(fd, &st) != 0 || !is_device_or_fifo(st) || flags < 0 ||
      ::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK) != 0) {
    ::close(fd);
    throw std::runtime_error("changed while it was opened");
  }
  file_ = ::open_memstream(&memory_, &memory_size_);
  if (!file_) {
    const int err = errno;
    ::close(fd);
    fail_errno(err);
  }
  device_ = fd;
  in_place_ = true;
}

AtomicFile::AtomicFile(const std::string& final_path) : final_(final_path) {
  struct stat st {};
  if (::stat(final_.c_str(), &st) == 0 && is_device_or_fifo(st)) {
    open_in_place();
    return;
  }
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
  if (in_place_) {
    std::free(memory_);
    if (device_ >= 0) ::close(device_);
    return;
  }
  if (!committed_) ::unlink(temp_.c_str());
}

void AtomicFile::commit_in_place() {
  errno = 0;
  const bool flushed = std::fflush(file_) == 0 && !std::ferror(file_);
  const int flush_err = errno ? errno : EIO;
  std::fclose(file_);  // the buffer stays, ours to free
  file_ = nullptr;
  if (!flushed) fail_errno(flush_err);
  for (size_t done = 0; done < memory_size_;) {
    const ssize_t n = ::write(device_, memory_ + done, memory_size_ - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) fail_errno(n < 0 ? errno : EIO);
    done += size_t(n);
  }
  const int fd = device_;
  device_ = -1;
  std::free(memory_);
  memory_ = nullptr;
  if (::close(fd) != 0 && errno != EINTR) fail_errno(errno);
  committed_ = true;
}

void AtomicFile::write(const void* data, size_t n) {
  if (n > 0 && std::fwrite(data, 1, n, file_) != n) fail_errno(errno ? errno : EIO);
}

void AtomicFile::commit() {
  if (in_place()) return commit_in_place();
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
