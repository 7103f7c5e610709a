// run_isolated: results and errors come back from the child; a child that hangs at its
// start on a lock held at the fork is killed and started again, then reported.
#include "core/isolate.h"

#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>

#include "core/errors.h"

namespace arbor {
namespace {

TEST(Isolate, ResultAndErrorsComeBackWithTheirType) {
  EXPECT_EQ(run_isolated([] { return std::string("abc\0def", 7); }, "f.vtp"),
            std::string("abc\0def", 7));
  try {
    run_isolated([]() -> std::string { throw InvalidInput("f.vtp: bad"); }, "f.vtp");
    FAIL() << "no exception";
  } catch (const InvalidInput& e) {
    EXPECT_STREQ(e.what(), "f.vtp: bad");
  }
  try {
    run_isolated([]() -> std::string { std::abort(); }, "f.vtp");
    FAIL() << "no exception";
  } catch (const IoError& e) {
    EXPECT_STREQ(e.what(),
                 "f.vtp: cannot read the file: the reader crashed on it (a corrupt file, or not of "
                 "its format)");
  }
}

// Answers of any length come back whole: empty, and 48 MiB (a 1M-triangle surface's size)
// with every byte value.
TEST(Isolate, LongAndEmptyAnswersComeBackWhole) {
  EXPECT_EQ(run_isolated([] { return std::string(); }, "f.vtp"), "");
  std::string big(48u << 20, '\0');
  for (size_t i = 0; i < big.size(); ++i) big[i] = static_cast<char>((i * 2654435761u) >> 13);
  const std::string got = run_isolated([&] { return big; }, "f.vtp");
  EXPECT_EQ(got.size(), big.size());
  EXPECT_TRUE(got == big);
}

// A mutex another thread holds while the process forks stays locked in the child for
// ever. Held through all three tries: one error naming the file; released: it reads.
TEST(Isolate, ChildHungOnALockHeldAtTheForkIsRetriedThenReported) {
  std::mutex m;
  std::mutex gate;
  std::condition_variable cv;
  bool held = false, release = false;
  std::thread holder([&] {
    std::unique_lock<std::mutex> g(gate);
    m.lock();
    held = true;
    cv.notify_all();
    cv.wait(g, [&] { return release; });
    m.unlock();
  });
  {
    std::unique_lock<std::mutex> g(gate);
    cv.wait(g, [&] { return held; });
  }
  auto work = [&] {
    m.lock();  // in the child: never returns while the copy of m is locked
    m.unlock();
    return std::string("read");
  };
  const auto t0 = std::chrono::steady_clock::now();
  try {
    run_isolated(work, "f.vtp");
    ADD_FAILURE() << "no exception";
  } catch (const IoError& e) {
    EXPECT_STREQ(e.what(),
                 "f.vtp: cannot read the file: the reader process hung three times at its start");
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GE(s, 3 * 2.0);  // each try is given 2 s
  EXPECT_LT(s, 60.0);
  {
    std::lock_guard<std::mutex> g(gate);
    release = true;
  }
  cv.notify_all();
  holder.join();
  EXPECT_EQ(run_isolated(work, "f.vtp"), "read");
}

}  // namespace
}  // namespace arbor
