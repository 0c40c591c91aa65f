// host/util/atomic_file.h — output files that appear whole or not at all.
// Owns: the temporary file beside the final name (`<name>.tmp-<pid>-<n>`,
// created exclusively: never through a planted symlink, never over another
// file), the checked flush, fsync and close, and the rename into place.  A
// killed run leaves the old file or the complete new one; a full disk or a
// file size limit is an error, not a truncated file renamed into place.
#pragma once

#include <cstdio>
#include <string>

namespace pray {

class AtomicFile {
 public:
  // Creates the temporary file; throws std::runtime_error with the reason
  // ("Permission denied") when it cannot.
  explicit AtomicFile(const std::string& final_path);
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  ~AtomicFile();  // removes the temporary file unless commit() renamed it

  FILE* get() const { return file_; }
  const std::string& temp_path() const { return temp_; }
  // Writes n bytes; throws std::runtime_error with the reason on failure.
  void write(const void* data, size_t n);
  // Flushes, fsyncs and closes (each checked), then renames into place;
  // throws std::runtime_error with the reason ("No space left on device").
  void commit();

 private:
  std::string final_, temp_;
  FILE* file_ = nullptr;
  bool committed_ = false;
};

}  // namespace pray
