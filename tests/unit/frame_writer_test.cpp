// app/frame_writer.h: frames written in order on their own thread, the queue
// bounded, the first error reported once and nothing written after it.
#include "app/frame_writer.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

namespace pray {
namespace {

TEST(FrameWriter, WritesEveryFrameInOrderAndTimesThem) {
  for (const int depth : {0, 1, 3}) {
    std::vector<int> written;
    std::mutex m;
    FrameWriter writer(depth);
    for (int f = 0; f < 6; ++f)
      writer.submit(f, [&, f] {
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
        std::lock_guard<std::mutex> lock(m);
        written.push_back(f);
      });
    writer.finish();
    EXPECT_EQ(written, (std::vector<int>{0, 1, 2, 3, 4, 5})) << depth;
    ASSERT_EQ(writer.write_ms().size(), 6u);
    for (const double ms : writer.write_ms()) EXPECT_GE(ms, 1.0) << depth;
  }
}

// A frame's image goes to the writer whole and its storage comes back for
// a later frame (spare()): no frame is copied, and the frames after the
// first ones allocate nothing.
TEST(FrameWriter, AWrittenImageIsWrittenWholeAndItsStorageComesBack) {
  for (const int depth : {0, 2}) {
    FrameWriter writer(depth, 2);
    EXPECT_TRUE(writer.spare().rgba.empty()) << depth;
    Image image(64, 32);
    image.pixel(3, 5)[1] = 0.5f;
    const float* storage = image.rgba.data();
    std::atomic<int> seen{0};
    writer.submit(0, std::move(image), [&](const Image& written) {
      if (written.rgba.data() == storage && written.pixel(3, 5)[1] == 0.5f) ++seen;
    });
    writer.finish();
    EXPECT_EQ(seen, 1) << depth;  // the very storage, not a copy
    const Image back = writer.spare();
    EXPECT_EQ(back.rgba.data(), storage) << depth;
    EXPECT_TRUE(writer.spare().rgba.empty()) << depth;  // taken once
  }
}

// The caller goes on while a frame is written: submit returns before the
// write is done (with room in the queue), and blocks when the queue is full.
TEST(FrameWriter, SubmitDoesNotWaitForTheWriteButTheQueueIsBounded) {
  std::atomic<bool> release{false};
  std::atomic<int> started{0};
  FrameWriter writer(1);
  auto slow = [&] {
    ++started;
    while (!release) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  };
  writer.submit(0, slow);  // taken by the thread
  while (started == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  writer.submit(1, slow);  // waits in the queue (depth 1): returns at once
  std::atomic<bool> third_in{false};
  std::thread caller([&] {
    writer.submit(2, slow);
    third_in = true;
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_FALSE(third_in) << "the queue held more frames than its depth";
  release = true;
  caller.join();
  writer.finish();
  EXPECT_EQ(started, 3);
}

TEST(FrameWriter, TheFirstErrorIsReportedOnceAndNothingIsWrittenAfterIt) {
  std::vector<int> written;
  FrameWriter writer(1);
  writer.submit(0, [&] { written.push_back(0); });
  writer.submit(1, [] { throw std::runtime_error("cannot write frame 1"); });
  bool thrown = false;
  try {
    for (int f = 2; f < 50; ++f) {
      writer.submit(f, [&, f] { written.push_back(f); });
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    writer.finish();
  } catch (const std::runtime_error& e) {
    thrown = true;
    EXPECT_STREQ(e.what(), "cannot write frame 1");
  }
  EXPECT_TRUE(thrown);
  writer.finish();  // reported once: no second throw
  ASSERT_FALSE(written.empty());
  EXPECT_EQ(written, std::vector<int>{0});
}

// Two writers have two frames in flight: a frame waits for no slower one.
TEST(FrameWriter, TwoWritersWriteTwoFramesAtOnce) {
  std::atomic<int> running{0}, most{0};
  FrameWriter writer(2, 2);
  for (int f = 0; f < 4; ++f)
    writer.submit(f, [&] {
      const int now = ++running;
      int seen = most.load();
      while (now > seen && !most.compare_exchange_weak(seen, now)) {
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(30));
      --running;
    });
  writer.finish();
  EXPECT_EQ(most, 2);
  for (const double ms : writer.write_ms()) EXPECT_GE(ms, 25.0);
}

}  // namespace
}  // namespace pray
