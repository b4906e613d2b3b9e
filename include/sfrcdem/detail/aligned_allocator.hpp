#pragma once
// 64-byte aligned storage for hot columns, so SIMD loads of a whole cache line are aligned.
//
// Large blocks come from mmap and so all start at the same offset within a page; a loop that
// streams a dozen such columns then maps them all onto the same L1 sets and stalls (bench/
// RESULTS.md measured 21 ns vs 4 ns per particle for the kick/drift pass). Each allocation is
// therefore shifted by a rotating multiple of 128 bytes within an over-allocated block; the
// real block address is kept just before the returned pointer. Addresses never reach results.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <new>

namespace sfrcdem::detail {

inline std::size_t next_column_skew() {
  static std::atomic<std::size_t> counter{0};
  return (counter.fetch_add(1, std::memory_order_relaxed) % 31) * 128;
}

template <class T, std::size_t Alignment = 64>
struct AlignedAllocator {
  static_assert(Alignment >= alignof(void*) && Alignment % alignof(void*) == 0);
  using value_type = T;
  template <class U>
  struct rebind {
    using other = AlignedAllocator<U, Alignment>;
  };
  AlignedAllocator() noexcept = default;
  template <class U>
  AlignedAllocator(const AlignedAllocator<U, Alignment>&) noexcept {}

  T* allocate(std::size_t n) {
    const std::size_t skew = next_column_skew();
    // Room for the header (one aligned slot), the skew and the data.
    const std::size_t bytes = n * sizeof(T) + Alignment + skew;
    auto* block = static_cast<std::byte*>(::operator new(bytes, std::align_val_t{Alignment}));
    std::byte* data = block + Alignment + skew;
    reinterpret_cast<void**>(data)[-1] = block;
    return reinterpret_cast<T*>(data);
  }
  void deallocate(T* p, std::size_t) noexcept {
    void* block = reinterpret_cast<void**>(p)[-1];
    ::operator delete(block, std::align_val_t{Alignment});
  }
  template <class U>
  bool operator==(const AlignedAllocator<U, Alignment>&) const noexcept { return true; }
};

}  // namespace sfrcdem::detail
