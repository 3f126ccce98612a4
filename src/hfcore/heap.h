// Heap settings for the memory the tools hold: a trim after a phase, one arena for all threads.
#ifndef HFCORE_HEAP_H_
#define HFCORE_HEAP_H_

#include <cstddef>

namespace hf {

// glibc keeps freed heap pages resident until a trim: after a phase that made and freed much,
// such as reading a mesh's faces and preparing the reference surface (dragon: ~100 MB freed
// but resident), what comes next would be measured with them (and a forked child counts a
// parent's). Takes milliseconds; elsewhere than glibc it does nothing.
void ReleaseFreeHeap();

// For an encoding tool, first in main(): one heap arena for all threads. glibc gives the
// threads of each ParallelFor heaps of their own, whose holes the buffers of the next stage
// (made on another thread) cannot fill: dragon's encode at 2 bpp peaks at 150-151 MiB resident
// with them and 137-138 MiB with one, for 2 % more encode time (2 cores). Decoding, whose
// patches allocate in parallel, takes 16 % longer with one (dragon: 54.6 -> 63.3 ms): the
// decoder keeps the default. The library never calls it: an application embedding hfdraco
// keeps its own allocator settings.
void UseOneHeapArena();

// Memory straight from the system's pages (mmap), not from the heap, for large short-lived
// buffers: freed, they leave no hole among the heap's longer-lived blocks, and glibc's
// threshold for mapping large blocks stays where it was (the interleaved tarp's symbols, a
// few MB made and freed at every cut, varied dragon's encoder peak by 7 MB from run to run
// when they came from the heap). Elsewhere than on a POSIX system (and in WebAssembly) from
// the heap.
void *AllocatePages(size_t bytes);
void FreePages(void *memory, size_t bytes);

template <typename T>
struct PageAllocator {
  using value_type = T;
  PageAllocator() = default;
  template <typename U>
  PageAllocator(const PageAllocator<U> &) {}
  T *allocate(size_t n) { return static_cast<T *>(AllocatePages(n * sizeof(T))); }
  void deallocate(T *p, size_t n) { FreePages(p, n * sizeof(T)); }
  template <typename U>
  bool operator==(const PageAllocator<U> &) const { return true; }
  template <typename U>
  bool operator!=(const PageAllocator<U> &) const { return false; }
};

}  // namespace hf

#endif  // HFCORE_HEAP_H_
