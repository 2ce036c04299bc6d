#include "core/safety/single_writer.hpp"

#include <gtest/gtest.h>

namespace ddmr::core {
namespace {

using Gate = SingleWriterGate<int>;

TEST(SingleWriterGate, the_first_writer_to_deliver_holds_the_stream) {
  Gate gate;
  EXPECT_FALSE(gate.holder());
  EXPECT_EQ(gate.on_sample(7), Gate::Verdict::kExpected);
  EXPECT_EQ(gate.on_sample(7), Gate::Verdict::kExpected);
  EXPECT_EQ(*gate.holder(), 7);
  EXPECT_EQ(gate.unexpected_samples(), 0u);
}

TEST(SingleWriterGate, a_second_writer_is_unexpected_while_the_holder_is_there) {
  Gate gate;
  gate.on_sample(7);
  EXPECT_EQ(gate.on_sample(9), Gate::Verdict::kUnexpected);
  EXPECT_EQ(gate.on_sample(9), Gate::Verdict::kUnexpected);
  EXPECT_EQ(gate.on_sample(11), Gate::Verdict::kUnexpected);
  EXPECT_EQ(gate.on_sample(7), Gate::Verdict::kExpected);
  EXPECT_EQ(gate.unexpected_samples(), 3u);
  EXPECT_EQ(gate.unexpected_writers(), 2u);
}

TEST(SingleWriterGate, once_the_holder_is_gone_the_next_writer_takes_the_stream) {
  Gate gate;
  gate.on_sample(7);
  gate.on_writer_gone(7);  // e.g. a netem restarted: its old self left
  EXPECT_EQ(gate.on_sample(9), Gate::Verdict::kExpected);
  EXPECT_EQ(*gate.holder(), 9);
  EXPECT_EQ(gate.on_sample(7), Gate::Verdict::kUnexpected);
}

TEST(SingleWriterGate, another_writer_leaving_changes_nothing_but_the_count_of_intruders) {
  Gate gate;
  gate.on_sample(7);
  gate.on_sample(9);
  gate.on_writer_gone(9);
  EXPECT_EQ(*gate.holder(), 7);
  EXPECT_EQ(gate.unexpected_writers(), 0u);
  EXPECT_EQ(gate.unexpected_samples(), 1u);  // what happened stays counted
}

}  // namespace
}  // namespace ddmr::core
