#include "app/frame_writer.h"

#include <algorithm>
#include <memory>
#include <utility>

#include "util/timer.h"

namespace pray {

FrameWriter::FrameWriter(int depth, int writers) : depth_(size_t(depth > 0 ? depth : 0)) {
  if (depth_ > 0)
    for (int k = 0; k < std::max(1, writers); ++k) threads_.emplace_back([this] { run(); });
}

FrameWriter::~FrameWriter() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    closing_ = true;
  }
  changed_.notify_all();
  for (auto& t : threads_)
    if (t.joinable()) t.join();
}

void FrameWriter::rethrow_error() {
  if (error_) {
    std::exception_ptr e = error_;
    error_ = nullptr;  // reported once
    std::rethrow_exception(e);
  }
}

void FrameWriter::submit(int frame, std::function<void()> write) {
  if (frame >= int(write_ms_.size())) {
    std::lock_guard<std::mutex> lock(mutex_);
    write_ms_.resize(size_t(frame) + 1, 0.0);
  }
  if (depth_ == 0) {
    const auto t0 = Clock::now();
    write();
    write_ms_[size_t(frame)] = ms_since(t0);
    return;
  }
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return queue_.size() < depth_ || error_ || failed_; });
  if (failed_ && !error_) return;  // reported already: the run is ending
  rethrow_error();
  queue_.push_back({frame, std::move(write)});
  changed_.notify_all();
}

void FrameWriter::submit(int frame, Image image, std::function<void(const Image&)> write) {
  // shared: a std::function must be copyable, an image is not copied
  auto held = std::make_shared<Image>(std::move(image));
  submit(frame, [this, held, write = std::move(write)] {
    write(*held);
    std::lock_guard<std::mutex> lock(spare_mutex_);
    spares_.push_back(std::move(*held));
  });
}

Image FrameWriter::spare() {
  std::lock_guard<std::mutex> lock(spare_mutex_);
  if (spares_.empty()) return {};
  Image image = std::move(spares_.back());
  spares_.pop_back();
  return image;
}

void FrameWriter::finish() {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return (queue_.empty() && busy_ == 0) || error_; });
  rethrow_error();
}

void FrameWriter::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    changed_.wait(lock, [&] { return !queue_.empty() || closing_; });
    if (queue_.empty()) return;  // closing, nothing left
    Job job = std::move(queue_.front());
    queue_.pop_front();
    if (failed_) continue;  // nothing written past a frame that failed
    ++busy_;
    lock.unlock();
    std::exception_ptr failed;
    const auto t0 = Clock::now();
    try {
      job.write();
    } catch (...) {
      failed = std::current_exception();
    }
    const double ms = ms_since(t0);
    lock.lock();
    --busy_;
    write_ms_[size_t(job.frame)] = ms;
    if (failed && !failed_) error_ = failed, failed_ = true;
    changed_.notify_all();
  }
}

}  // namespace pray
