// core::RingDeque against std::deque: the same elements in the same order through
// random pushes, ordered inserts and pops, across its growth and wrap-around, and its
// slots reused once it has reached its length.
#include <gtest/gtest.h>

#include <deque>
#include <random>
#include <vector>

#include "core/base/ring_deque.hpp"

namespace ddmr::core {
namespace {

TEST(RingDeque, holds_what_a_std_deque_holds_through_random_pushes_inserts_and_pops) {
  RingDeque<int> ring;
  std::deque<int> reference;
  std::mt19937 rng(7);
  for (int step = 0; step < 20000; ++step) {
    const auto what = rng() % 10;
    if (what < 4) {
      ring.push_back(step);
      reference.push_back(step);
    } else if (what < 6) {
      const std::size_t at = reference.empty() ? 0 : rng() % (reference.size() + 1);
      ring.insert(at, -step);
      reference.insert(reference.begin() + static_cast<std::ptrdiff_t>(at), -step);
    } else if (!reference.empty()) {
      ring.pop_front();
      reference.pop_front();
    }
    ASSERT_EQ(ring.size(), reference.size()) << "step " << step;
    for (std::size_t i = 0; i < reference.size(); ++i) ASSERT_EQ(ring[i], reference[i]) << "step " << step << " index " << i;
    if (!reference.empty()) {
      ASSERT_EQ(ring.front(), reference.front());
      ASSERT_EQ(ring.back(), reference.back());
    }
  }
}

TEST(RingDeque, partition_point_is_the_first_element_that_fails) {
  RingDeque<int> ring;
  for (int i = 0; i < 40; ++i) ring.push_back(i);
  for (int i = 0; i < 25; ++i) ring.pop_front();  // the live part wraps around the slots
  for (int i = 40; i < 60; ++i) ring.push_back(i);
  EXPECT_EQ(ring.partition_point([](int v) { return v < 25; }), 0u);
  EXPECT_EQ(ring.partition_point([](int v) { return v <= 44; }), 20u);
  EXPECT_EQ(ring.partition_point([](int v) { return v < 1000; }), ring.size());
}

TEST(RingDeque, a_slot_pushed_again_keeps_the_buffer_its_element_owns) {
  RingDeque<std::vector<double>> ring;
  for (int i = 0; i < 16; ++i) ring.push_back_slot().assign(8, 1.0);
  const double* first = ring.front().data();
  ring.pop_front();
  ring.push_back_slot().assign(8, 2.0);  // full at 16 slots: the popped first slot is the next
  EXPECT_EQ(ring.back().data(), first);  // its vector, reused (same length: no reallocation)
  EXPECT_EQ(ring.back()[0], 2.0);
  EXPECT_EQ(ring.size(), 16u);
}

TEST(RingDeque, reserved_room_takes_pushes_and_inserts_without_moving_the_elements) {
  RingDeque<int> ring;
  ring.reserve(100);  // more than the 16 slots a first push makes
  ring.push_back(0);
  const int* first = &ring.front();
  for (int i = 1; i < 99; ++i) ring.push_back(i);
  ring.insert(50, -1);
  EXPECT_EQ(&ring.front(), first);  // no growth: the slots were there from the start
  ASSERT_EQ(ring.size(), 100u);
  EXPECT_EQ(ring[50], -1);
  EXPECT_EQ(ring[51], 50);
  EXPECT_EQ(ring.back(), 98);
}

}  // namespace
}  // namespace ddmr::core
