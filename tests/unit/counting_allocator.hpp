#pragma once
// A counting replacement of the heap allocator (malloc and friends, which operator new
// calls), for the tests that show a loop allocates nothing per cycle. Include it in
// exactly one source file of a test binary (it defines malloc). Counting is off until
// an AllocationCount is alive; while one is, every allocation is counted, and the call
// stacks of the first few are kept so that a failure names where they came from.
#include <execinfo.h>
#include <malloc.h>
#include <mm_malloc.h>
#include <stdlib.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <cerrno>
#include <string>
#include <utility>

namespace ddmr::testing {

namespace alloc_detail {
inline std::atomic<bool> counting{false};  // every thread's allocations
inline thread_local bool counting_here = false;  // this thread's only
inline std::atomic<std::uint64_t> count{0};
constexpr int kStacks = 3, kFrames = 16;
inline std::array<std::array<void*, kFrames>, kStacks> stacks{};
inline std::array<int, kStacks> depths{};
inline thread_local bool inside = false;  // backtrace() may allocate itself

inline void on_new() {
  if (!(counting.load(std::memory_order_relaxed) || counting_here) || inside) return;
  const std::uint64_t n = count.fetch_add(1);
  if (n < kStacks) {
    inside = true;
    depths[n] = ::backtrace(stacks[n].data(), kFrames);
    inside = false;
  }
}
}  // namespace alloc_detail

// Counts the allocations made while it lives: by every thread, or by the thread that
// made it only (kThisThread: a loop's own, not the middleware threads' beside it).
class AllocationCount {
 public:
  enum Scope { kAllThreads, kThisThread };
  explicit AllocationCount(Scope scope = kAllThreads) : scope_(scope) {
    // backtrace() loads its unwinder on first use, which allocates: do it before counting.
    void* frame[1];
    ::backtrace(frame, 1);
    alloc_detail::count.store(0);
    if (scope_ == kAllThreads) alloc_detail::counting.store(true);
    if (scope_ == kThisThread) alloc_detail::counting_here = true;
  }
  ~AllocationCount() {
    alloc_detail::counting.store(false);
    alloc_detail::counting_here = false;
  }
  AllocationCount(const AllocationCount&) = delete;
  AllocationCount& operator=(const AllocationCount&) = delete;

  std::uint64_t count() const { return alloc_detail::count.load(); }
  // The call stacks of the first allocations, symbolised as far as the binary allows
  // (addr2line -e BINARY resolves the addresses of a static function).
  std::string where() const {
    const bool was = alloc_detail::counting.exchange(false);
    const bool here = std::exchange(alloc_detail::counting_here, false);
    std::string out;
    const std::uint64_t n = std::min<std::uint64_t>(count(), alloc_detail::kStacks);
    for (std::uint64_t i = 0; i < n; ++i) {
      out += "allocation " + std::to_string(i + 1) + ":\n";
      char** names = ::backtrace_symbols(alloc_detail::stacks[i].data(), alloc_detail::depths[i]);
      for (int f = 1; f < alloc_detail::depths[i]; ++f) out += std::string("  ") + (names ? names[f] : "?") + "\n";
      std::free(names);
    }
    alloc_detail::counting.store(was);
    alloc_detail::counting_here = here;
    return out;
  }

 private:
  Scope scope_;
};

}  // namespace ddmr::testing

// The C allocator itself is replaced (glibc lets a program define malloc and friends,
// and keeps its own as __libc_*): operator new calls it, and so does Eigen, whose
// vectors and matrices allocate with malloc, not operator new.
extern "C" {
void* __libc_malloc(std::size_t);
void __libc_free(void*);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);

void* malloc(std::size_t n) noexcept {
  ddmr::testing::alloc_detail::on_new();
  return __libc_malloc(n);
}
void free(void* p) noexcept { __libc_free(p); }
void* calloc(std::size_t n, std::size_t size) noexcept {
  ddmr::testing::alloc_detail::on_new();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t n) noexcept {
  ddmr::testing::alloc_detail::on_new();
  return __libc_realloc(p, n);
}
void* memalign(std::size_t alignment, std::size_t n) noexcept {
  ddmr::testing::alloc_detail::on_new();
  return __libc_memalign(alignment, n);
}
void* aligned_alloc(std::size_t alignment, std::size_t n) noexcept {
  ddmr::testing::alloc_detail::on_new();
  return __libc_memalign(alignment, n);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t n) noexcept {
  ddmr::testing::alloc_detail::on_new();
  *out = __libc_memalign(alignment, n);
  return *out != nullptr ? 0 : ENOMEM;
}
}
