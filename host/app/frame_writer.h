// host/app/frame_writer.h — writes a run's frames on threads of their own, so
// that the next frame's plans go out and its tiles render while this one's
// image is encoded and written, several frames in flight when one frame's
// write takes longer than a frame.
// Owns: the bounded queue of frames to write, its writer threads, the first
// write error and the written images' storage, for the frames to come.
#pragma once

#include <condition_variable>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "io/image.h"

namespace pray {

class FrameWriter {
 public:
  // At most `depth` frames wait (each holds its image): submit() blocks
  // beyond that.  depth 0 writes on the caller's thread.  `writers` threads
  // take the frames in order and write them at once (one: in order).
  explicit FrameWriter(int depth = 2, int writers = 1);
  // Joins the thread; a job still queued is written, an error not yet
  // reported by submit()/finish() is dropped (the run is failing already).
  ~FrameWriter();
  FrameWriter(const FrameWriter&) = delete;
  FrameWriter& operator=(const FrameWriter&) = delete;

  // Queues `write` (frame `frame`).  Rethrows the error of a job that
  // failed before; after an error no later job starts (nothing written past
  // a frame that could not be, but those already being written).
  void submit(int frame, std::function<void()> write);
  // Queues the writing of `image`, frame `frame`'s, by `write`; once
  // written, its storage is kept for spare().
  void submit(int frame, Image image, std::function<void(const Image&)> write);
  // The storage of an image written before (any content, any size), else an
  // empty image: the next frame renders into it, so that a frame handed to
  // the writer is neither copied nor allocated afresh (at 4096^2 either
  // costs about as much as deflating it).
  Image spare();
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
  int busy_ = 0;  // jobs being written
  bool closing_ = false, failed_ = false;
  std::exception_ptr error_;
  std::vector<double> write_ms_;
  std::mutex spare_mutex_;
  std::vector<Image> spares_;
  std::vector<std::thread> threads_;
};

}  // namespace pray
