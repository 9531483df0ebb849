#pragma once
// Counts every heap allocation of the test process, the library included (which is compiled without
// EIGEN_RUNTIME_NO_MALLOC): glibc lets an executable interpose malloc, calloc and realloc; forwarding to the
// __libc_* entry points keeps one heap, so glibc's free stays valid. Not under AddressSanitizer, which owns malloc
// itself (FLEXLINK_COUNT_MALLOC is then 0). Include it in exactly one source file of a test executable: it defines
// malloc.
#include <cstddef>

namespace flexlink::test {
inline long g_heap_allocations = 0;  //!< allocations so far (stays 0 where they are not counted)
}

#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__)
#define FLEXLINK_COUNT_MALLOC 1
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* malloc(std::size_t n) noexcept {
  ++flexlink::test::g_heap_allocations;
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t size) noexcept {
  ++flexlink::test::g_heap_allocations;
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t n) noexcept {
  ++flexlink::test::g_heap_allocations;
  return __libc_realloc(p, n);
}
}
#else
#define FLEXLINK_COUNT_MALLOC 0
#endif
