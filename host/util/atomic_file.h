// host/util/atomic_file.h — output files that appear whole or not at all.
// Owns: the temporary file beside the final name (`<name>.tmp-<pid>-<n>`,
// created exclusively: never through a planted symlink, never over another
// file), the checked flush, fsync and close, and the rename into place.  A
// killed run leaves the old file or the complete new one; a full disk or a
// file size limit is an error, not a truncated file renamed into place.
// A final name that is a character device or a FIFO (/dev/null, a pipe to
// another program; also through a symbolic link) is written in place,
// never renamed over: the bytes are gathered in memory and written to it
// at commit().  A symbolic link to a regular file is replaced by the new
// file; its target is never written.
#pragma once

#include <cstdio>
#include <string>

namespace pray {

class AtomicFile {
 public:
  // Creates the temporary file, or opens the device or FIFO; throws
  // std::runtime_error with the reason ("Permission denied", "a FIFO that
  // no process reads") when it cannot.
  explicit AtomicFile(const std::string& final_path);
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  ~AtomicFile();  // removes the temporary file unless commit() renamed it

  // Where to write: seekable in either mode.
  FILE* get() const { return file_; }
  bool in_place() const { return in_place_; }
  // Writes n bytes; throws std::runtime_error with the reason on failure.
  void write(const void* data, size_t n);
  // Flushes, fsyncs and closes (each checked), then renames into place (a
  // device or FIFO: writes the bytes to it and closes it); throws
  // std::runtime_error with the reason ("No space left on device").
  void commit();

 private:
  void open_in_place();
  void commit_in_place();

  std::string final_, temp_;
  FILE* file_ = nullptr;
  bool committed_ = false;
  bool in_place_ = false;   // a device or FIFO, written in place: never unlinked
  int device_ = -1;         // its descriptor until commit() closes it
  char* memory_ = nullptr;  // its bytes until commit() (open_memstream)
  size_t memory_size_ = 0;
};

}  // namespace pray
