// One contiguous, 64-byte aligned buffer of values (one value array of a grid).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdlib>
#include <new>
#include <span>
#include <utility>

namespace hjzones {

// Backs the 2 MB-aligned interior of [data, data + bytes) with huge pages: now where its pages are
// already in memory (MADV_COLLAPSE, Linux 6.1 and later), from the first touch otherwise
// (MADV_HUGEPAGE), whatever the system's transparent-huge-page default. For arrays read at
// scattered places, where 4 KB pages cost a TLB miss nearly every read (docs/benchmarks.md: a 7D
// zone query over the whole grid 1.1 -> 0.9 microseconds). Best effort: where the kernel refuses,
// nothing changes but the speed.
void advise_huge_pages(const void* data, std::size_t bytes);

template <class T>
class AlignedArray {
 public:
  static constexpr std::size_t alignment = 64;  // a cache line; enough for AVX-512 loads

  AlignedArray() = default;
  explicit AlignedArray(std::size_t n) : size_(n) {
    if (n == 0) return;
    const std::size_t bytes = (n * sizeof(T) + alignment - 1) / alignment * alignment;
    data_ = static_cast<T*>(std::aligned_alloc(alignment, bytes));
    if (!data_) throw std::bad_alloc();
  }
  AlignedArray(std::size_t n, T fill) : AlignedArray(n) { std::fill_n(data_, n, fill); }
  AlignedArray(const AlignedArray& o) : AlignedArray(o.size_) {
    std::copy_n(o.data_, size_, data_);
  }
  AlignedArray(AlignedArray&& o) noexcept
      : data_(std::exchange(o.data_, nullptr)), size_(std::exchange(o.size_, 0)) {}
  AlignedArray& operator=(AlignedArray o) noexcept {
    swap(o);
    return *this;
  }
  ~AlignedArray() { std::free(data_); }

  void swap(AlignedArray& o) noexcept {
    std::swap(data_, o.data_);
    std::swap(size_, o.size_);
  }
  T* data() { return data_; }
  const T* data() const { return data_; }
  std::size_t size() const { return size_; }
  T& operator[](std::size_t i) { return data_[i]; }
  const T& operator[](std::size_t i) const { return data_[i]; }
  std::span<T> span() { return {data_, size_}; }
  std::span<const T> span() const { return {data_, size_}; }
  T* begin() { return data_; }
  T* end() { return data_ + size_; }
  const T* begin() const { return data_; }
  const T* end() const { return data_ + size_; }

 private:
  T* data_ = nullptr;
  std::size_t size_ = 0;
};

}  // namespace hjzones
