// Core-to-core latency of this machine: two threads pinned to CPUs A and B pass one cache line
// back and forth; prints the mean round trip. The engine's threads hand particle and contact
// data between cores every step (docs/performance.md §2), so its two-thread gain depends on
// this figure: tens of ns for cores that share a cache, hundreds for cores that do not.
//   core_latency [CPU_A CPU_B] [ROUND_TRIPS]      (default 0 1 200000)
#include <pthread.h>
#include <sched.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>

namespace {

alignas(64) std::atomic<long> line{0};

bool pin(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  return pthread_setaffinity_np(pthread_self(), sizeof set, &set) == 0;
}

}  // namespace

int main(int argc, char** argv) {
  const int a = argc > 2 ? std::atoi(argv[1]) : 0, b = argc > 2 ? std::atoi(argv[2]) : 1;
  const long trips = argc > 3 ? std::atol(argv[3]) : 200000;
  if (trips < 1) return std::fprintf(stderr, "core_latency: ROUND_TRIPS must be >= 1\n"), 2;
  bool pinned_b = true;
  std::thread partner([&] {
    pinned_b = pin(b);
    for (long i = 0; i < trips; ++i) {
      while (line.load(std::memory_order_acquire) != 2 * i + 1) {
      }
      line.store(2 * i + 2, std::memory_order_release);
    }
  });
  const bool pinned_a = pin(a);
  const auto start = std::chrono::steady_clock::now();
  for (long i = 0; i < trips; ++i) {
    line.store(2 * i + 1, std::memory_order_release);
    while (line.load(std::memory_order_acquire) != 2 * i + 2) {
    }
  }
  const double ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - start).count();
  partner.join();
  std::printf("cpus %d and %d%s: round trip %.1f ns (%ld round trips)\n", a, b,
              pinned_a && pinned_b ? "" : " (not pinned)", ns / static_cast<double>(trips), trips);
  return 0;
}
