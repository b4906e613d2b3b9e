#pragma once
// Deterministic parallel loops (OpenMP when the program is compiled with it, else serial).
// Work is cut into chunks whose bounds depend only on the problem size, never on the thread
// count; a chunk writes only data it owns (its contacts' slots, its own partial sums), and the
// partial results are combined afterwards in chunk order. So a run gives the same bits on 1, 2
// or 16 threads (docs/performance.md §1).
#include <cstddef>
#include <exception>
#include <stdexcept>
#include <string>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace sfrcdem::core {

/// Contacts (or particles) per chunk: large enough that scheduling costs nothing, small enough
/// that a few thousand contacts still spread over the threads.
inline constexpr std::size_t kChunkSize = 1024;

inline std::size_t chunk_count(std::size_t n) { return (n + kChunkSize - 1) / kChunkSize; }

/// Whether this build can run loops on more than one thread.
inline constexpr bool threads_available() {
#ifdef _OPENMP
  return true;
#else
  return false;
#endif
}

/// The number of threads a loop given `requested` really uses (1 without OpenMP).
inline int threads_used(int requested) { return threads_available() && requested > 1 ? requested : 1; }

/// The thread count a new Simulation starts with (SimulationOptions::threads); 1 unless a
/// program sets it, e.g. from its --threads option. A process-wide default is harmless here:
/// the count changes the speed, never the result.
inline int& default_thread_count() {
  static int count = 1;
  return count;
}
inline void set_default_threads(int threads) {
  if (threads < 1) throw std::invalid_argument("the thread count must be >= 1, got " + std::to_string(threads));
  default_thread_count() = threads;
}

/// Calls f(k) for every chunk k in [0, count) on up to `threads` threads. f must write only
/// chunk-owned data. An exception leaves the loop after every chunk has run; the one of the
/// lowest chunk is rethrown, which is the one a serial loop would have met first.
template <class F>
void for_each_chunk(std::size_t count, int threads, F&& f) {
#ifdef _OPENMP
  if (threads > 1 && count > 1) {
    std::exception_ptr error;
    std::size_t error_chunk = count;
#pragma omp parallel for schedule(static) num_threads(threads)
    for (std::ptrdiff_t k = 0; k < static_cast<std::ptrdiff_t>(count); ++k) {
      try {
        f(static_cast<std::size_t>(k));
      } catch (...) {
#pragma omp critical(sfrcdem_chunk_error)
        if (static_cast<std::size_t>(k) < error_chunk) error_chunk = static_cast<std::size_t>(k), error = std::current_exception();
      }
    }
    if (error) std::rethrow_exception(error);
    return;
  }
#else
  (void)threads;
#endif
  for (std::size_t k = 0; k < count; ++k) f(k);
}

/// Particle range [first, last) of chunk k over n (padded) particles.
struct ChunkRange {
  std::size_t first, last;
};
inline ChunkRange chunk_range(std::size_t k, std::size_t n) {
  return {k * kChunkSize, n < (k + 1) * kChunkSize ? n : (k + 1) * kChunkSize};
}

}  // namespace sfrcdem::core
