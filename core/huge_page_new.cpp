// Replaces the global operator new of the program it is linked into (the arbormesh
// executable, the benchmarks and the test runners; never a library): blocks of 4 MiB and
// more are marked for transparent huge pages (madvise MADV_HUGEPAGE) before their first
// touch. The per-vertex and per-triangle arrays of a 2 M-triangle surface are 8–50 MB
// each; with 4 KiB pages their first touch costs one page fault per 4 KiB, which on this
// project's virtual machines was about a fifth of the outlet stage (240 k faults). Where
// the kernel's THP mode is "never" the advice is ignored. Memory still comes from and
// returns to malloc/free, exactly as with the default operator new.
#include <sys/mman.h>

#include <cstdint>
#include <cstdlib>
#include <new>

namespace {

constexpr std::size_t kHugePage = std::size_t(2) << 20;
constexpr std::size_t kAdviseFrom = std::size_t(4) << 20;

void advise_huge(void* p, std::size_t n) {
  const std::uintptr_t a = reinterpret_cast<std::uintptr_t>(p);
  const std::uintptr_t lo = (a + kHugePage - 1) & ~(kHugePage - 1);
  const std::uintptr_t hi = (a + n) & ~(kHugePage - 1);
  if (hi > lo) (void)madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);
}

}  // namespace

void* operator new(std::size_t n) {
  void* p = std::malloc(n ? n : 1);
  if (!p) throw std::bad_alloc();
  if (n >= kAdviseFrom) advise_huge(p, n);
  return p;
}

void* operator new[](std::size_t n) { return ::operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
