// Rows of a pair loop shared out among the threads of a parallel region: each thread works
// through a contiguous block of its own, front to back, and a thread whose block is done takes
// chunks from the back of the block with the most rows left.
//
// Why not an OpenMP schedule: a static split waits for the slower core (the cores of a shared
// machine can differ in speed by a quarter or more), and a dynamic one deals the chunks out in
// turn, so that every thread meets a neighbourhood the other has just had in its cache (at
// N = 1e5 the force pass was 13 % slower per row on two threads than on one). Contiguous blocks
// keep each core's cache warm, and the stealing at the end balances unequal cores.
//
// Which thread computes a row never changes the row's result, so loops written with it give the
// same bits on any number of threads.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>

namespace sphflood {

class RowSplit {
 public:
  // Rows [0, rows) in `threads` blocks, handed out `chunk` rows at a time (chunk >= 1); rows
  // below 2^32.
  RowSplit(std::size_t rows, int threads, std::size_t chunk)
      : threads_(std::max(1, threads)), chunk_(std::max<std::size_t>(1, chunk)),
        blocks_(std::make_unique<Block[]>(static_cast<std::size_t>(threads_))) {
    if (rows > 0xffffffffu) throw std::length_error("RowSplit: more than 2^32 - 1 rows");
    for (int t = 0; t < threads_; ++t) {
      const std::uint64_t begin = rows * static_cast<std::size_t>(t) / static_cast<std::size_t>(threads_);
      const std::uint64_t end = rows * static_cast<std::size_t>(t + 1) / static_cast<std::size_t>(threads_);
      blocks_[static_cast<std::size_t>(t)].range.store(pack(begin, end), std::memory_order_relaxed);
    }
  }

  // The next rows [begin, end) for thread `thread`; false when no row is left anywhere.
  bool next(int thread, std::size_t& begin, std::size_t& end) {
    if (thread >= 0 && thread < threads_ && take_front(blocks_[static_cast<std::size_t>(thread)], begin, end))
      return true;
    for (;;) {
      // The block with the most rows left; its back chunk is the one farthest from its owner.
      int best = -1;
      std::uint64_t most = 0;
      for (int t = 0; t < threads_; ++t) {
        const std::uint64_t r = blocks_[static_cast<std::size_t>(t)].range.load(std::memory_order_relaxed);
        if (back(r) > front(r) && back(r) - front(r) > most) {
          most = back(r) - front(r);
          best = t;
        }
      }
      if (best < 0) return false;
      if (take_back(blocks_[static_cast<std::size_t>(best)], begin, end)) return true;
    }
  }

 private:
  // One block's remaining rows [front, back), both in one word so that the owner taking from the
  // front and another thread taking from the back never take the same row.
  struct alignas(64) Block {
    std::atomic<std::uint64_t> range{0};
  };
  static constexpr std::uint64_t pack(std::uint64_t front, std::uint64_t back) { return front << 32 | back; }
  static constexpr std::uint64_t front(std::uint64_t r) { return r >> 32; }
  static constexpr std::uint64_t back(std::uint64_t r) { return r & 0xffffffffu; }

  bool take_front(Block& b, std::size_t& begin, std::size_t& end) const {
    std::uint64_t r = b.range.load(std::memory_order_relaxed);
    for (;;) {
      if (front(r) >= back(r)) return false;
      const std::uint64_t f = std::min<std::uint64_t>(back(r), front(r) + chunk_);
      if (b.range.compare_exchange_weak(r, pack(f, back(r)), std::memory_order_relaxed)) {
        begin = front(r);
        end = f;
        return true;
      }
    }
  }

  bool take_back(Block& b, std::size_t& begin, std::size_t& end) const {
    std::uint64_t r = b.range.load(std::memory_order_relaxed);
    for (;;) {
      if (front(r) >= back(r)) return false;
      const std::uint64_t k = back(r) - front(r) > chunk_ ? back(r) - chunk_ : front(r);
      if (b.range.compare_exchange_weak(r, pack(front(r), k), std::memory_order_relaxed)) {
        begin = k;
        end = back(r);
        return true;
      }
    }
  }

  int threads_;
  std::uint64_t chunk_;
  std::unique_ptr<Block[]> blocks_;
};

}  // namespace sphflood
