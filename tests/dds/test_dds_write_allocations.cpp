// What a DDS write of our sample types allocates on the writing thread (the loops' and
// the netem release path's cost), in steady state: two participants on the real-time
// profile (UDP over loopback), a reliable keep-all writer as the nodes use, a warm-up,
// then every heap allocation of the writer's thread counted over many writes. Our layer
// (Writer::write, dds::to_wire) adds nothing; the figure is Fast DDS 2.9's own, printed,
// and held to what was measured so that a change shows.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "../unit/counting_allocator.hpp"
#include "core/nodes/messages.hpp"
#include "dds/conversions.hpp"
#include "dds/inbox.hpp"
#include "dds/participant.hpp"
#include "dds/reader.hpp"
#include "dds/topics.hpp"
#include "dds/writer.hpp"
#include "through_transports.hpp"

namespace {

using namespace std::chrono_literals;
using namespace ddmr::dds;
using ddmr::testing::AllocationCount;

ParticipantOptions options(const std::string& name) {
  EXPECT_TRUE(ddmr::dds::testing::deliver_through_transports());
  ParticipantOptions o;
  o.domain_id = static_cast<std::uint32_t>(200 + getpid() % 30);
  o.profiles_file = DDMR_SOURCE_DIR "/deploy/dds/profiles.xml";
  o.participant_profile = ddmr::dds::profile::kParticipantUdpLoopback;
  o.name = name;
  o.topic_suffix = "_alloc" + std::to_string(getpid());
  return o;
}

constexpr std::uint64_t kWarmUp = 1000, kCounted = 2000;
// Measured with Fast DDS 2.9.1 (Debian 12): 10 per write (the writer's history change,
// the matched-reader walk through a std::function, the acknowledgment check of
// StatefulWriter), and now and then one more in 2000 writes (20001: the history grows
// while acknowledgments lag). Nothing of ours allocates (the core's
// cycle allocates nothing, tests/unit/test_no_allocation.cpp).
constexpr std::uint64_t kPerWriteBound = 10;
constexpr std::uint64_t kGrowthPerWrites = 100;  // at most one growth allocation per this many writes

// Writes `warm_up` then `counted` samples at 1 kHz, checks that the reader got every
// sample, prints the allocations of the counted writes on this thread and checks them
// against `bound` per write.
template <class PubSubType, class MakeSample>
void check_allocations_per_write(const char* type, const TopicSpec<PubSubType>& spec, MakeSample make,
                                 std::uint64_t warm_up, std::uint64_t counted, std::uint64_t bound) {
  std::string where;
  Participant sender(options("sender"));
  Participant receiver(options("receiver"));
  Inbox inbox;
  Writer<PubSubType> writer(sender, spec);
  Reader<PubSubType> reader(receiver, spec, inbox);
  EXPECT_TRUE(writer.wait_for_matched(1, 10s));
  EXPECT_TRUE(reader.wait_for_matched(1, 10s));
  std::vector<typename PubSubType::type> batch;
  auto next = std::chrono::steady_clock::now();
  std::uint64_t seq = 0;
  const auto write_some = [&](std::uint64_t n) {
    for (std::uint64_t i = 0; i < n; ++i) {
      const auto& sample = make(++seq);  // a temporary, or a wire object the maker reuses
      EXPECT_TRUE(writer.write(sample));
      next += 1ms;
      std::this_thread::sleep_until(next);
    }
  };
  write_some(warm_up);
  std::uint64_t allocations = 0;
  {
    AllocationCount count(AllocationCount::kThisThread);
    write_some(counted);
    allocations = count.count();
    if (allocations > 0) where = count.where();
  }
  EXPECT_TRUE(writer.wait_for_acknowledgments(5s));
  EXPECT_EQ(reader.received(), warm_up + counted);
  std::printf("DDS write of %s: %llu allocations in %llu writes (%.3f per write) on the writer's thread\n", type,
              static_cast<unsigned long long>(allocations), static_cast<unsigned long long>(counted),
              static_cast<double>(allocations) / static_cast<double>(counted));
  ::testing::Test::RecordProperty("allocations", std::to_string(allocations));
  EXPECT_LE(allocations, counted * bound + counted / kGrowthPerWrites) << where;
}


TEST(DdsWriteAllocations, a_heading_sample_write_allocates_within_the_measured_bound) {
  check_allocations_per_write(
      "HeadingSample", topic::kHeadingRaw,
      [](std::uint64_t seq) {
        return to_wire(ddmr::core::HeadingMessage{1, seq, static_cast<ddmr::core::TimeNs>(seq) * 1'000'000,
                                                  ddmr::core::HeadingSample{0.1, 0.2, 0.3}});
      },
      kWarmUp, kCounted, kPerWriteBound);
}

TEST(DdsWriteAllocations, a_command_write_allocates_within_the_measured_bound) {
  check_allocations_per_write(
      "Command", topic::kCommandDownlink,
      [](std::uint64_t seq) {
        const auto t = static_cast<ddmr::core::TimeNs>(seq) * 1'000'000;
        return to_wire(ddmr::core::CommandMessage{
            1, seq, t, ddmr::core::CommandSample{0.5, 1.0, 0.1, 0.0, t - 300'000'000, 0.0}, 1.2, 1.1, 1.0});
      },
      kWarmUp, kCounted, kPerWriteBound);
}

// With the model-based downlink a command carries two reference-model points: filled into
// one reused wire object (as the netem's and the operator's ports do), their sequences
// keep their capacity and add nothing to Fast DDS's own allocations.
TEST(DdsWriteAllocations, a_command_with_model_points_written_from_a_reused_wire_object_allocates_no_more) {
  ::ddmr::Command wire;
  check_allocations_per_write(
      "Command with model points", topic::kCommandDownlink,
      [&wire](std::uint64_t seq) -> const ::ddmr::Command& {
        const auto t = static_cast<ddmr::core::TimeNs>(seq) * 1'000'000;
        ddmr::core::CommandMessage m{
            1, seq, t, ddmr::core::CommandSample{0.5, 1.0, 0.1, 0.0, t - 300'000'000, 0.0}, 1.2, 1.1, 1.0};
        for (ddmr::core::ModelPoint* p : {&m.command.reference_now, &m.command.reference_delayed}) {
          p->order = 3;
          p->x = {0.1, 0.2, 0.3};
          p->input = 0.5;
          p->change_count = 1 + static_cast<int>(seq % 3);  // the count varies from command to command
          for (int i = 0; i < p->change_count; ++i) {
            p->changes[static_cast<std::size_t>(i)] = ddmr::core::InputChange{(i + 1) * 1'000'000, 0.6};
          }
        }
        to_wire(m, wire);
        return wire;
      },
      kWarmUp, kCounted, kPerWriteBound);
}

}  // namespace
