// bench_dds_probe: one DDS hop between two processes of this host, for bench/run.sh.
// A writer process writes N samples of one of our wire types (HeadingSample or Command),
// each stamped with the steady clock (CLOCK_MONOTONIC, which every process of a host
// shares) at the moment of writing; a reader process notes the steady clock when it has
// the sample in hand and prints the one-way latency's min, mean, sd, p50, p99, max [us]
// as one JSON line. Two layers, the same transport and QoS (deploy/dds/profiles.xml, the
// "stream" endpoint profile; --transport udp: the real-time nodes' participant, UDP on
// loopback; shm: the lockstep nodes', shared memory):
//   raw   Fast DDS directly: the latency is taken in the middleware's listener callback,
//         the floor a sample cannot arrive below;
//   ddmr  through the project's wrappers (common/dds: Participant, Writer, Reader, Inbox):
//         the latency is taken in the waiting thread once Inbox::wait_until woke it, as a
//         node's loop sees the sample.
//   bench_dds_probe --layer raw|ddmr --role writer|reader [--type heading|command]
//                   [--transport udp|shm] [--domain D] [--samples N] [--period-us P]
//                   [--profiles FILE]
#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <sys/resource.h>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "dds/config.hpp"
#include "dds/inbox.hpp"
#include "dds/participant.hpp"
#include "dds/reader.hpp"
#include "dds/topics.hpp"
#include "dds/writer.hpp"

namespace {

namespace fdds = eprosima::fastdds::dds;
using ReturnCode = eprosima::fastrtps::types::ReturnCode_t;

std::int64_t steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

struct ProbeOptions {
  std::string layer, role, type = "heading", transport = "udp";
  std::uint32_t domain = 90;
  std::uint32_t samples = 5000;
  std::uint32_t period_us = 1000;
  std::string profiles = ddmr::dds::default_profiles_path();
  std::chrono::seconds match_timeout{15};
};

// This process's CPU time so far (user + system, every thread) [us].
double cpu_us() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  const auto us = [](const timeval& t) { return static_cast<double>(t.tv_sec) * 1e6 + static_cast<double>(t.tv_usec); };
  return us(u.ru_utime) + us(u.ru_stime);
}

std::string topic_name(const ProbeOptions& o) { return "bench/probe/" + o.type; }
bool shm(const ProbeOptions& o) { return o.transport == "shm"; }
const char* participant_profile(const ProbeOptions& o) {
  return shm(o) ? ddmr::dds::profile::kParticipantDefault : ddmr::dds::profile::kParticipantUdpLoopback;
}

// The latencies a reader collected, as one JSON line.
// `cpu`: the CPU this process spent from the first sample to the last [us].
void report(const ProbeOptions& o, std::vector<double> us, std::uint32_t expected, double cpu) {
  if (us.empty()) throw std::runtime_error("no sample received");
  // Where the slowest sample came (the n-th received, from 1): a stall at the start is
  // the reliable protocol repairing what was sent before both sides had matched.
  const auto slowest = static_cast<std::size_t>(std::max_element(us.begin(), us.end()) - us.begin()) + 1;
  std::sort(us.begin(), us.end());
  const double n = static_cast<double>(us.size());
  double sum = 0.0, sq = 0.0;
  for (double v : us) sum += v;
  const double mean = sum / n;
  for (double v : us) sq += (v - mean) * (v - mean);
  const auto at = [&](double q) { return us[std::min(us.size() - 1, static_cast<std::size_t>(q * n))]; };
  fmt::print(
      "{{\"layer\": \"{}\", \"transport\": \"{}\", \"type\": \"{}\", \"received\": {}, \"expected\": {}, \"min_us\": {:.1f}, "
      "\"mean_us\": {:.1f}, \"sd_us\": {:.1f}, \"p50_us\": {:.1f}, \"p99_us\": {:.1f}, \"max_us\": {:.1f}, \"max_at_sample\": {}, "
      "\"reader_cpu_us\": {:.0f}}}\n",
      o.layer, o.transport, o.type, us.size(), expected, us.front(), mean, std::sqrt(sq / n), at(0.5), at(0.99),
      us.back(), slowest, cpu);
}

// Writes the samples at the period; `write(stamp, seq)` writes one.
// Prints the CPU the writing took as {"writer_cpu_us": ...}.
// The writer has matched the reader; the reader may not have matched the writer yet, and
// what it gets before that waits for the reliable protocol's repair: the first sample
// then came 80 ms late (measured, in one run of two, raw and common/dds alike), which
// made the hop's p99 that of the start-up. So the writer lets discovery settle first.
constexpr std::chrono::milliseconds kSettleAfterMatch{500};

template <class Write>
void write_paced(const ProbeOptions& o, Write write) {
  std::this_thread::sleep_for(kSettleAfterMatch);
  const double cpu_start = cpu_us();
  const auto period = std::chrono::microseconds(o.period_us);
  auto next = std::chrono::steady_clock::now();
  for (std::uint32_t seq = 1; seq <= o.samples; ++seq) {
    std::this_thread::sleep_until(next);
    write(steady_ns(), seq);
    next += period;
  }
  fmt::print("{{\"writer_cpu_us\": {:.0f}, \"written\": {}}}\n", cpu_us() - cpu_start, o.samples);
}

template <class Sample>
void fill(Sample& s, std::int64_t stamp, std::uint32_t seq) {
  s.robot_id(1);
  s.seq(seq);
  s.stamp_ns(stamp);
}

// --- raw Fast DDS ------------------------------------------------------------------

template <class PubSubType>
class RawReaderListener : public fdds::DataReaderListener {
 public:
  explicit RawReaderListener(std::uint32_t expected) : expected_(expected) { latencies_.reserve(expected); }
  void on_data_available(fdds::DataReader* reader) override {
    typename PubSubType::type sample;
    fdds::SampleInfo info;
    while (reader->take_next_sample(&sample, &info) == ReturnCode::RETCODE_OK) {
      const std::int64_t now = steady_ns();
      if (!info.valid_data) continue;
      std::lock_guard<std::mutex> lock(mutex_);
      if (latencies_.empty()) cpu_at_first_ = cpu_us();
      latencies_.push_back(static_cast<double>(now - sample.stamp_ns()) / 1e3);
      if (latencies_.size() >= expected_) {
        cpu_at_last_ = cpu_us();
        done_.notify_all();
      }
    }
  }
  void on_subscription_matched(fdds::DataReader*, const fdds::SubscriptionMatchedStatus& s) override {
    matched_ = s.current_count;
  }
  std::vector<double> wait(std::chrono::nanoseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait_for(lock, timeout, [&] { return latencies_.size() >= expected_; });
    return latencies_;
  }
  std::atomic<int> matched_{0};
  double cpu_at_first_ = 0.0, cpu_at_last_ = 0.0;  // [us], under the mutex

 private:
  std::uint32_t expected_;
  std::mutex mutex_;
  std::condition_variable done_;
  std::vector<double> latencies_;
};

class RawWriterListener : public fdds::DataWriterListener {
 public:
  void on_publication_matched(fdds::DataWriter*, const fdds::PublicationMatchedStatus& s) override {
    matched_ = s.current_count;
  }
  std::atomic<int> matched_{0};
};

template <class PubSubType>
int run_raw(const ProbeOptions& o) {
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  if (factory->load_XML_profiles_file(o.profiles) != ReturnCode::RETCODE_OK)
    throw std::runtime_error("cannot load " + o.profiles);
  fdds::DomainParticipant* participant =
      factory->create_participant_with_profile(o.domain, participant_profile(o));
  if (participant == nullptr) throw std::runtime_error("create_participant_with_profile failed");
  fdds::TypeSupport type(new PubSubType());
  type.register_type(participant);
  fdds::Topic* topic = participant->create_topic(topic_name(o), type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  if (topic == nullptr) throw std::runtime_error("create_topic failed");
  if (o.role == "writer") {
    fdds::Publisher* pub = participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    fdds::DataWriterQos qos;
    if (pub->get_datawriter_qos_from_profile(ddmr::dds::profile::kStream, qos) != ReturnCode::RETCODE_OK)
      throw std::runtime_error("no data_writer profile 'stream'");
    RawWriterListener listener;
    fdds::DataWriter* writer = pub->create_datawriter(topic, qos, &listener);
    if (writer == nullptr) throw std::runtime_error("create_datawriter failed");
    const auto deadline = std::chrono::steady_clock::now() + o.match_timeout;
    while (listener.matched_ < 1 && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    if (listener.matched_ < 1) throw std::runtime_error("no reader matched");
    typename PubSubType::type sample;
    write_paced(o, [&](std::int64_t stamp, std::uint32_t seq) {
      fill(sample, stamp, seq);
      writer->write(&sample);
    });
    writer->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(5, 0));
  } else {
    fdds::Subscriber* sub = participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    fdds::DataReaderQos qos;
    if (sub->get_datareader_qos_from_profile(ddmr::dds::profile::kStream, qos) != ReturnCode::RETCODE_OK)
      throw std::runtime_error("no data_reader profile 'stream'");
    RawReaderListener<PubSubType> listener(o.samples);
    fdds::DataReader* reader = sub->create_datareader(topic, qos, &listener);
    if (reader == nullptr) throw std::runtime_error("create_datareader failed");
    const auto run_time = std::chrono::microseconds(std::uint64_t{o.samples} * o.period_us);
    std::vector<double> us = listener.wait(o.match_timeout + run_time + std::chrono::seconds(5));
    sub->delete_datareader(reader);  // no callback runs after this
    report(o, us, o.samples, listener.cpu_at_last_ - listener.cpu_at_first_);
  }
  participant->delete_contained_entities();
  factory->delete_participant(participant);
  return 0;
}

// --- through common/dds ------------------------------------------------------------

template <class PubSubType>
int run_ddmr(const ProbeOptions& o) {
  ddmr::dds::ParticipantOptions po;
  po.domain_id = o.domain;
  po.profiles_file = o.profiles;
  po.participant_profile = participant_profile(o);  // as a real-time (udp) or lockstep (shm) node
  po.name = "bench-probe-" + o.role;
  ddmr::dds::Participant participant(po);
  const std::string name = topic_name(o);
  const ddmr::dds::TopicSpec<PubSubType> topic{name.c_str(), ddmr::dds::profile::kStream, false};
  if (o.role == "writer") {
    ddmr::dds::Writer<PubSubType> writer(participant, topic);
    if (!writer.wait_for_matched(1, o.match_timeout)) throw std::runtime_error("no reader matched");
    typename PubSubType::type sample;
    write_paced(o, [&](std::int64_t stamp, std::uint32_t seq) {
      fill(sample, stamp, seq);
      writer.write(sample);
    });
    writer.wait_for_acknowledgments(std::chrono::seconds(5));
  } else {
    ddmr::dds::Inbox inbox;
    ddmr::dds::Reader<PubSubType> reader(participant, topic, inbox);
    std::vector<double> us;
    us.reserve(o.samples);
    std::vector<typename PubSubType::type> batch;
    double cpu_at_first = 0.0;
    const auto run_time = std::chrono::microseconds(std::uint64_t{o.samples} * o.period_us);
    const auto deadline = ddmr::dds::Inbox::Clock::now() + o.match_timeout + run_time + std::chrono::seconds(5);
    while (us.size() < o.samples) {
      if (!inbox.wait_until(deadline, [&] { return reader.available() > 0; })) break;
      reader.take(batch);
      const std::int64_t now = steady_ns();
      if (us.empty()) cpu_at_first = cpu_us();
      for (const auto& s : batch) us.push_back(static_cast<double>(now - s.stamp_ns()) / 1e3);
    }
    report(o, us, o.samples, cpu_us() - cpu_at_first);
  }
  return 0;
}

template <class PubSubType>
int run(const ProbeOptions& o) {
  return o.layer == "raw" ? run_raw<PubSubType>(o) : run_ddmr<PubSubType>(o);
}

}  // namespace

int main(int argc, char** argv) {
  ProbeOptions o;
  CLI::App cli("bench_dds_probe: one-way latency of one DDS hop between two processes of this host");
  cli.add_option("--layer", o.layer, "raw (Fast DDS directly) or ddmr (common/dds)")
      ->required()
      ->check(CLI::IsMember({"raw", "ddmr"}));
  cli.add_option("--role", o.role, "writer or reader")->required()->check(CLI::IsMember({"writer", "reader"}));
  cli.add_option("--type", o.type, "heading (HeadingSample) or command (Command)")
      ->check(CLI::IsMember({"heading", "command"}));
  cli.add_option("--transport", o.transport, "udp (as in real time) or shm (as in lockstep)")
      ->check(CLI::IsMember({"udp", "shm"}));
  cli.add_option("--domain", o.domain, "DDS domain id")->check(CLI::Range(0u, 232u));
  cli.add_option("--samples", o.samples, "samples to write")->check(CLI::Range(1u, 10'000'000u));
  cli.add_option("--period-us", o.period_us, "write period [us]")->check(CLI::Range(1u, 1'000'000u));
  cli.add_option("--profiles", o.profiles, "Fast DDS XML profiles")->check(CLI::ExistingFile);
  CLI11_PARSE(cli, argc, argv);
  try {
    return o.type == "heading" ? run<ddmr::HeadingSamplePubSubType>(o) : run<ddmr::CommandPubSubType>(o);
  } catch (const std::exception& e) {
    fmt::print(stderr, "bench_dds_probe ({} {}): {}\n", o.layer, o.role, e.what());
    return 1;
  }
}
