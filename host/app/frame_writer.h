// host/app/frame_writer.h — writes a run's frames on a thread of its own, so
// that the next frame's plans go out and its tiles render while this one's
// image is encoded and written: the master does not wait for the disk.
// Owns: the bounded queue of frames to write and the first write error.
#pragma once

#include <condition_variable>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace pray {

class FrameWriter {
 public:
  // At most `depth` frames wait (each holds its image): submit() blocks
  // beyond that.  depth 0 writes on the caller's thread.
  explicit FrameWriter(int depth = 2);
  // Joins the thread; a job still queued is written, an error not yet
  // reported by submit()/finish() is dropped (the run is failing already).
  ~FrameWriter();
  FrameWriter(const FrameWriter&) = delete;
  FrameWriter& operator=(const FrameWriter&) = delete;

  // Queues `write` (frame `frame`).  Rethrows the error of a job that
  // failed before; after an error no later job runs (nothing written past a
  // frame that could not be).
  void submit(int frame, std::function<void()> write);
  // Waits for every job; rethrows the first error.
  void finish();
  // Milliseconds each frame's write took, by frame (0 for one not written).
  const std::vector<double>& write_ms() const { return write_ms_; }

 private:
  struct Job {
    int frame;
    std::function<void()> write;
  };
  void run();
  void rethrow_error();

  const size_t depth_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<Job> queue_;
  bool busy_ = false, closing_ = false, failed_ = false;
  std::exception_ptr error_;
  std::vector<double> write_ms_;
  std::thread thread_;
};

}  // namespace pray
