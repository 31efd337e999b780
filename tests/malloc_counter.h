// Counts every malloc / calloc / realloc of the process (all threads, all libraries) while
// g_counting is set, by interposing glibc's allocator entry points. Include it in exactly one
// source file of a test executable (it defines the functions). Under AddressSanitizer (which owns
// malloc) nothing is interposed and BIOMORPH_NO_MALLOC_HOOK is defined: skip the test then.
#pragma once

#include <atomic>
#include <cstddef>

#if defined(__SANITIZE_ADDRESS__)
#define BIOMORPH_NO_MALLOC_HOOK 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(memory_sanitizer)
#define BIOMORPH_NO_MALLOC_HOOK 1
#endif
#endif

#ifndef BIOMORPH_NO_MALLOC_HOOK
namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
inline void CountAllocation() {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

extern "C" {
void* __libc_malloc(size_t size);
void* __libc_calloc(size_t count, size_t size);
void* __libc_realloc(void* pointer, size_t size);
void* malloc(size_t size) {
  CountAllocation();
  return __libc_malloc(size);
}
void* calloc(size_t count, size_t size) {
  CountAllocation();
  return __libc_calloc(count, size);
}
void* realloc(void* pointer, size_t size) {
  CountAllocation();
  return __libc_realloc(pointer, size);
}
}
#endif
