#include "hfcore/heap.h"

#include <cstddef>  // defines __GLIBC__ where the C library is glibc

#include <new>

#ifdef __GLIBC__
#include <malloc.h>
#endif
// Not in WebAssembly, whose mmap is its heap anyway.
#if (defined(__unix__) || defined(__APPLE__)) && !defined(__EMSCRIPTEN__)
#include <sys/mman.h>
#define HF_HAVE_MMAP 1
#endif

namespace hf {

void ReleaseFreeHeap() {
#ifdef __GLIBC__
  malloc_trim(0);
#endif
}

void UseOneHeapArena() {
#ifdef __GLIBC__
  mallopt(M_ARENA_MAX, 1);
#endif
}

void *AllocatePages(size_t bytes) {
  if (bytes == 0) return nullptr;
#ifdef HF_HAVE_MMAP
  void *p = mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (p == MAP_FAILED) throw std::bad_alloc();
  return p;
#else
  return ::operator new(bytes);
#endif
}

void FreePages(void *memory, size_t bytes) {
  if (memory == nullptr) return;
#ifdef HF_HAVE_MMAP
  munmap(memory, bytes);
#else
  (void)bytes;
  ::operator delete(memory);
#endif
}

}  // namespace hf
