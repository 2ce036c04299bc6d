#pragma once
// A double-ended queue on a ring of slots, for the histories and windows that a
// real-time loop appends to and drops from at every cycle. Its slots are objects that
// live as long as the ring: pop_front() only moves the start, and a push reuses the
// slot (assigned, or filled in place through push_back_slot(), which keeps the buffers
// an element such as an Eigen vector owns). So once the queue has reached its steady
// length it never allocates or frees, unlike std::deque, which allocates and frees a
// block every few hundred elements for ever. Elements are addressed by index from the
// front; insert() shifts the later ones by move-assignment (no allocation either).
#include <cstddef>
#include <utility>
#include <vector>

namespace ddmr::core {

template <typename T>
class RingDeque {
 public:
  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  T& operator[](std::size_t i) { return slots_[slot(i)]; }
  const T& operator[](std::size_t i) const { return slots_[slot(i)]; }
  T& front() { return (*this)[0]; }
  const T& front() const { return (*this)[0]; }
  T& back() { return (*this)[size_ - 1]; }
  const T& back() const { return (*this)[size_ - 1]; }

  // The slot after the back, now part of the queue, with whatever an earlier element
  // left in it: assign every field.
  T& push_back_slot() {
    if (size_ == slots_.size()) grow();
    ++size_;
    return back();
  }
  void push_back(T value) { push_back_slot() = std::move(value); }
  // Inserts before index `i` (0 <= i <= size()).
  void insert(std::size_t i, T value) { insert_slot(i) = std::move(value); }
  // The slot at index `i` (0 <= i <= size()) after the later elements have moved one
  // on, holding what the moves left in it: assign every field (as push_back_slot()).
  T& insert_slot(std::size_t i) {
    push_back_slot();
    for (std::size_t j = size_ - 1; j > i; --j) (*this)[j] = std::move((*this)[j - 1]);
    return (*this)[i];
  }
  // Room for `n` elements, so that no push or insert allocates until the queue is longer.
  void reserve(std::size_t n) {
    while (slots_.size() < n) grow();
  }
  void pop_front() {
    head_ = slot(1);
    --size_;
  }

  // The first index whose element fails `pred` (elements that satisfy it come first).
  template <class Pred>
  std::size_t partition_point(Pred pred) const {
    std::size_t lo = 0, hi = size_;
    while (lo < hi) {
      const std::size_t mid = lo + (hi - lo) / 2;
      if (pred((*this)[mid])) {
        lo = mid + 1;
      } else {
        hi = mid;
      }
    }
    return lo;
  }

 private:
  // The slot count is a power of two, so the wrap is a mask: every element access goes
  // through here, and a 64-bit division costs tens of cycles.
  std::size_t slot(std::size_t i) const { return (head_ + i) & mask_; }
  // Twice the slots, the elements moved to the front in order (only while the queue
  // is longer than it ever was).
  void grow() {
    std::vector<T> bigger(slots_.empty() ? kFirstSlots : 2 * slots_.size());
    for (std::size_t i = 0; i < size_; ++i) bigger[i] = std::move((*this)[i]);
    slots_.swap(bigger);
    mask_ = slots_.size() - 1;
    head_ = 0;
  }

  static constexpr std::size_t kFirstSlots = 16;  // a power of two
  std::vector<T> slots_;
  std::size_t mask_ = 0;  // slots_.size() - 1 once there are slots
  std::size_t head_ = 0;
  std::size_t size_ = 0;
};

}  // namespace ddmr::core
