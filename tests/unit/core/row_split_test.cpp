// Tests for RowSplit, the share-out of a pair loop's rows among threads.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

#include "sphflood/core/row_split.hpp"

using sphflood::RowSplit;

namespace {

// Every row claimed by `workers` threads at once (thread t calls next(t)); how often each was.
std::vector<int> claim_counts(std::size_t rows, int threads, std::size_t chunk, int workers) {
  RowSplit split(rows, threads, chunk);
  std::vector<std::atomic<int>> seen(rows);
  std::vector<std::thread> pool;
  for (int t = 0; t < workers; ++t)
    pool.emplace_back([&, t] {
      for (std::size_t b = 0, e = 0; split.next(t, b, e);)
        for (std::size_t i = b; i < e; ++i) seen[i].fetch_add(1, std::memory_order_relaxed);
    });
  for (auto& th : pool) th.join();
  std::vector<int> out(rows);
  for (std::size_t i = 0; i < rows; ++i) out[i] = seen[i].load();
  return out;
}

}  // namespace

TEST(RowSplit, EveryRowExactlyOnceUnderConcurrentClaims) {
  for (const std::size_t rows : {0u, 1u, 7u, 1000u, 100003u})
    for (const int threads : {1, 2, 3, 8})
      for (const std::size_t chunk : {1u, 64u, 2048u}) {
        const std::vector<int> seen = claim_counts(rows, threads, chunk, threads);
        for (std::size_t i = 0; i < rows; ++i)
          ASSERT_EQ(seen[i], 1) << "row " << i << " of " << rows << ", " << threads << " threads, chunk " << chunk;
      }
}

TEST(RowSplit, AThreadAloneTakesTheOthersBlocks) {
  // A team smaller than the split (one thread of four turns up): it finishes its own block and
  // then steals every other one.
  const std::vector<int> seen = claim_counts(10000, 4, 100, 1);
  for (std::size_t i = 0; i < seen.size(); ++i) ASSERT_EQ(seen[i], 1) << "row " << i;
}

TEST(RowSplit, OwnBlockComesFirstInOrder) {
  // Thread 1 of 2 over 1000 rows owns [500, 1000): its claims run through it front to back
  // before it steals from thread 0's block, which it takes from the back.
  RowSplit split(1000, 2, 100);
  std::vector<std::size_t> starts;
  for (std::size_t b = 0, e = 0; split.next(1, b, e);) {
    EXPECT_EQ(e - b, 100u);
    starts.push_back(b);
  }
  const std::vector<std::size_t> expected{500, 600, 700, 800, 900, 400, 300, 200, 100, 0};
  EXPECT_EQ(starts, expected);
}
