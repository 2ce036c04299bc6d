#pragma once
// The network emulator of one link (docs/theory.md §5): an
// impairment model in the manner of Linux tc-netem (delay with jitter and correlation,
// loss, duplication, reordering), followed by a constant-delay playout buffer
// (timestamp-and-hold): a sample stamped at its source is released to its consumer
// shortly before stamp + hold, never after; one whose emulated arrival is later than
// stamp + hold is late and dropped (counted).
//
// Pure: no clock reads (time is an argument), no middleware, randomness from a
// std::mt19937_64 owned by the Impairment and seeded from the parameters, so a run
// is reproducible: the same seed and the same sequence of calls give the same result.
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <iterator>
#include <limits>
#include <optional>
#include <random>
#include <utility>
#include <vector>

#include "core/base/ring_deque.hpp"
#include "core/base/time.hpp"
#include "core/link/loop_timing.hpp"

namespace ddmr::core {

// Shape of the delay around its mean (YAML names in the comments). With u the
// (correlated) underlying uniform variate in (0, 1), the drawn delay is
// delay + jitter * t(u):
enum class DelayDistribution {
  kUniform,       // "uniform":      t = 2u - 1, so delay ± jitter (tc's default)
  kNormal,        // "normal":       t = Phi^-1(u), jitter is the standard deviation
  kPareto,        // "pareto":       t = (4/3) ((1 - u)^(-1/3) - 3/2): the Pareto law of
                  //                 shape 3 (tc's table), shifted to mean 0; t >= -2/3,
                  //                 standard deviation 2/sqrt(3) ~ 1.155, heavy right tail
                  //                 (tc caps t at 4 by its 16-bit table; we do not)
  kParetoNormal,  // "paretonormal": t = (Phi^-1(u) + 3 t_pareto(u)) / 4 at the same u, as
                  //                 tc's table: a blend of the two quantile functions
                  //                 (1/4 normal + 3/4 pareto), not a random choice between
                  //                 them; mean 0, standard deviation ~ 1.05
};

enum class LossModel {
  kNone,            // "none"
  kBernoulli,       // "bernoulli": `loss`, `loss_correlation`
  kGilbertElliott,  // "gilbert_elliott": ge_p, ge_r, ge_h, ge_k
  kFourState,       // "four_state": p13, p31, p32, p23, p14
};

const char* to_string(DelayDistribution d);  // the YAML name, e.g. "paretonormal"
const char* to_string(LossModel m);          // the YAML name, e.g. "gilbert_elliott"

// A scheduled fault of one link (YAML: links.<link>.episodes): every sample stamped in
// [start, start + duration) is lost (kind "outage") or gets extra_delay more network
// delay (kind "delay": a late burst when the delay passes the hold). The random stream
// is drawn as without episodes, so the decisions outside them do not change.
struct LinkEpisode {
  enum class Kind { kOutage, kDelay };
  Kind kind = Kind::kOutage;
  double start = 0.0;        // [s] >= 0
  double duration = 0.0;     // [s] > 0
  double extra_delay = 0.0;  // [s] kind delay: > 0, in (0, 3600]; kind outage: 0
};
const char* to_string(LinkEpisode::Kind k);  // the YAML name: "outage" | "delay"

// The impairment of one link (YAML: links.<link>.impairment.*). Probabilities are
// in [0, 1], correlations in [0, 1). Times are in seconds here (as written in the
// scenario) and in ns everywhere else.
//
// Correlation. For the delay, as in tc-netem, the underlying uniform variate is
// u_n = (1 - rho) fresh_n + rho u_{n-1}; it keeps the mean but narrows the spread (its
// variance shrinks by (1 - rho) / (1 + rho): rho = 0.9 leaves 23 % of the nominal
// standard deviation) and bends the shape, exactly like tc. For the yes/no events
// (loss, duplicate, reorder) we do NOT copy tc, whose blend biases the rate (with
// loss 10 % and correlation 90 % tc loses far fewer than 10 %); each is a two-state
// Markov chain with P(event | event before) = p + rho (1 - p) and P(event | none
// before) = p (1 - rho): the long-run rate stays exactly p and successive events have
// correlation rho.
struct ImpairmentParams {
  // Delay.
  double delay = 0.0;              // [s] mean one-way network delay, in [0, 3600]
  double jitter = 0.0;             // [s] spread, in [0, 3600]: half-width (uniform), std dev (normal), scale (pareto*)
  double delay_correlation = 0.0;  // [-] rho of the underlying uniform, in [0, 1)
  DelayDistribution distribution = DelayDistribution::kUniform;
  // A negative draw is impossible for uniform: validate() requires jitter <= delay.
  // Normal and paretonormal are unbounded below (a normal draw is negative with
  // probability Phi(-delay/jitter) whatever the ratio) and pareto reaches
  // delay - 2/3 jitter, so a jitter <= delay rule would neither prevent it nor be
  // needed; instead a negative draw becomes 0 and is counted (`truncated` in
  // LinkStats), which also raises the mean delay: check that count in a run's stats.

  // Loss.
  LossModel loss_model = LossModel::kNone;
  double loss = 0.0;              // [-] bernoulli: probability a sample is lost
  double loss_correlation = 0.0;  // [-] bernoulli: correlation of successive losses, in [0, 1)
  // Gilbert-Elliott (tc "loss gemodel p r 1-h 1-k"): a Good and a Bad state; each
  // sample is lost with the loss probability of the current state, then the state moves.
  // Here h and k are the probabilities of getting through (the literature's and the
  // kernel's h, k): tc's command line takes 1-h and 1-k, so tc "gemodel P R X Y" is
  // ge_p = P, ge_r = R, ge_h = 1 - X, ge_k = 1 - Y. The defaults (h = 0, k = 1) are tc's:
  // the simple Gilbert model, every sample lost in Bad and none in Good (tc also
  // defaults r to 1 - p; here r defaults to 1 and should be given).
  // Long-run loss rate: (r (1 - k) + p (1 - h)) / (p + r).
  double ge_p = 0.0;  // [-] P(Good -> Bad) per sample
  double ge_r = 1.0;  // [-] P(Bad -> Good) per sample
  double ge_h = 0.0;  // [-] P(sample gets through | Bad); loss probability in Bad is 1 - h
  double ge_k = 1.0;  // [-] P(sample gets through | Good); loss probability in Good is 1 - k
  // Four-state Markov model (Salsano et al., "GI" model; tc "loss state p13 p31 p32
  // p23 p14"), states as tc numbers them:
  //   1 = sample delivered in a gap period (good reception),
  //   2 = sample delivered within a burst period,
  //   3 = sample lost within a burst period,
  //   4 = isolated loss within a gap period.
  // Each sample moves the chain one step; it is lost when the state entered is 3 or 4.
  // From 1: to 3 with p13, to 4 with p14, else stay; from 2: to 3 with p23, else stay;
  // from 3: to 1 with p31, to 2 with p32, else stay; from 4: always back to 1.
  // Needs p13 + p14 <= 1 and p31 + p32 <= 1. Defaults: p31 = 1, p23 = 1, the rest 0
  // (tc's, except that tc defaults p31 to 1 - p13: give p31).
  double p13 = 0.0;  // [-] gap -> burst loss
  double p31 = 1.0;  // [-] burst loss -> gap
  double p32 = 0.0;  // [-] burst loss -> delivered within the burst
  double p23 = 1.0;  // [-] delivered within the burst -> burst loss
  double p14 = 0.0;  // [-] gap -> isolated loss

  // Duplication: a duplicated sample gets a second copy with its own delay draw
  // (the playout buffer delivers the sample once). Lost samples are not duplicated.
  double duplicate = 0.0;              // [-] probability
  double duplicate_correlation = 0.0;  // [-] in [0, 1)

  // Reordering, as tc: a reordered copy skips the delay draw and is sent after the
  // constant `reorder_delay` instead (tc sends it at once: reorder_delay = 0), so it
  // overtakes copies sent before it. Decided per copy.
  double reorder = 0.0;              // [-] probability
  double reorder_correlation = 0.0;  // [-] in [0, 1)
  double reorder_delay = 0.0;        // [s] delay of a reordered copy, in [0, 3600]

  // Scheduled faults (fault injection), by sample stamp.
  std::vector<LinkEpisode> episodes;

  // Throws ConfigError naming the field and the rule. Parameters of a loss model other
  // than the selected one must keep their defaults (catches "loss: 0.1" with no model).
  void validate() const;
};

// The fate of one offered sample.
struct Decision {
  struct Copy {
    TimeNs delay = 0;        // [ns] emulated network delay of this copy, >= 0
    bool reordered = false;  // sent with reorder_delay instead of a drawn delay
    bool truncated = false;  // the drawn delay was negative and became 0
  };
  bool lost = false;
  int copies = 0;  // 0 when lost, 1, or 2 when duplicated; copy[0..copies) are valid
  std::array<Copy, 2> copy{};
};

// Draws one Decision per offered sample, in offer order. Deterministic for a given
// seed and number of calls (the random stream is std::mt19937_64, fully specified by
// the standard; no std:: distributions, whose output is implementation-defined).
class Impairment {
 public:
  // Validates `params` (throws ConfigError).
  Impairment(const ImpairmentParams& params, std::uint64_t seed);

  // The decision for the sample stamped `stamp` (episodes are scheduled by stamp).
  Decision offer(TimeNs stamp);
  const ImpairmentParams& params() const { return params_; }

 private:
  double uniform();            // [0, 1)
  bool event(double p, double rho, bool& previous);
  bool loss_event();
  TimeNs draw_delay(bool& truncated);

  ImpairmentParams params_;
  std::mt19937_64 rng_;
  double delay_mean_ns_;
  double jitter_ns_;
  TimeNs reorder_delay_ns_;
  struct Episode {
    LinkEpisode::Kind kind;
    TimeNs start, end, extra_delay;  // [ns]
  };
  std::vector<Episode> episodes_;
  double last_u_;              // previous underlying delay variate (correlation)
  bool last_loss_ = false;     // previous Bernoulli loss (correlation)
  bool last_duplicate_ = false;
  bool last_reorder_ = false;
  bool ge_bad_ = false;        // Gilbert-Elliott: in the Bad state
  int four_state_ = 1;         // four-state model: current state 1..4
};

// The playout side of one link.
struct LinkParams {
  TimeNs hold = 0;          // [ns] tau_link, the constant delay the playout enforces (>= 0)
  TimeNs release_lead = 0;  // [ns] the netem releases at stamp + hold - release_lead, so the
                            // transport to the consumer (which gates at stamp + hold) is
                            // absorbed; in [0, hold]
  ImpairmentParams impairment;
  std::uint64_t seed = 1;   // of the impairment's random stream
  void validate() const;    // throws ConfigError ("hold", "release_lead", "impairment.<field>")
};

// received = delivered + lost + late + duplicate_offers + pending_size().
struct LinkStats {
  std::uint64_t received = 0;          // offer() calls
  std::uint64_t lost = 0;              // samples the loss model dropped
  std::uint64_t late = 0;              // samples none of whose copies arrived by stamp + hold
  std::uint64_t late_copies = 0;       // copies that arrived after stamp + hold (>= late)
  std::uint64_t duplicated = 0;        // samples the impairment duplicated (delivered once)
  std::uint64_t duplicate_offers = 0;  // offers of a stamp already offered (transport duplicates)
  std::uint64_t reordered = 0;         // samples whose emulated arrival order differs from stamp order
  std::uint64_t truncated = 0;         // copies whose negative delay draw became 0
  std::uint64_t delivered = 0;         // samples released
  std::uint64_t release_errors = 0;    // record_release() calls
  TimeNs release_error_min = 0;        // [ns]
  double release_error_mean = 0.0;     // [ns]
  TimeNs release_error_p99 = 0;        // [ns], 1 us resolution
  TimeNs release_error_max = 0;        // [ns]
  std::uint64_t released_past_gate = 0;  // released after stamp + hold: late at the consumer
                                         // whatever the transport (real time only)
  std::uint64_t past_gate_came_in_late = 0;  // of them, those scheduled at an arrival after
                                             // stamp + hold - lead: their source's lateness
};

// A release that left after its consumer's gate (stamp + hold), in the netem's run time.
// Kept so that a late release can be set beside what the host did meanwhile (bench/run.sh's
// timer probe): from `scheduled` on when the sample came in by stamp + hold - lead (the
// lateness is the netem's), from `stamp` on when it came in later and was scheduled at its
// arrival (then its source, or the emulated delay, left the netem less than the lead).
struct PastGateRelease {
  TimeNs stamp = 0;           // [ns]
  TimeNs scheduled = 0;       // [ns]
  TimeNs actual = 0;          // [ns]
  bool came_in_late = false;  // scheduled at its arrival, after stamp + hold - lead
};

// One of a link's slowest releases (real time), in the netem's run time: kept so that
// they can be set beside what the host did at those instants (bench/report.py looks
// for a period of the host's clock they recur at).
struct SlowRelease {
  TimeNs scheduled = 0;  // [ns]
  TimeNs error = 0;      // actual - scheduled [ns]
};

// Timestamp-and-hold behind the impairment. For every offered sample: the impairment
// decides loss, copies and their delays; a copy's emulated arrival is
// max(stamp + delay, received_at) (the real transport latency is part of the network
// delay); the sample is due at max(first arrival, stamp + hold - release_lead), or
// late (dropped) if its first arrival is after stamp + hold. Released samples come out
// in stamp order among those due at once. (Two samples can come out of stamp order
// across calls only when the earlier one arrives within release_lead of its deadline;
// the consumer sorts by stamp.)
//
// Memory stays bounded: the pending samples (each due by stamp + hold), and the stamps
// offered within 2 hold of the latest time seen (the max of every received_at and
// now), which duplicate detection needs. An offer older than that window cannot be
// released in time anyway; it is counted late without a decision (it may be a
// transport duplicate of a forgotten sample; the two cannot be told apart).
template <typename Payload>
class PlayoutBuffer {
 public:
  struct Released {
    TimeNs stamp;       // [ns] when the sample was taken at its source
    Payload payload;
    TimeNs release_at;  // [ns] scheduled release time
  };

  // Validates `params` (throws ConfigError).
  explicit PlayoutBuffer(const LinkParams& params)
      : params_(validated(params)), impairment_(params_.impairment, params_.seed) {}

  const LinkParams& params() const { return params_; }

  // What became of an offer, for per-sample logs (the delay histogram).
  enum class Fate { kScheduled, kLost, kLate, kDuplicateOffer };
  struct Offered {
    Fate fate;
    TimeNs network_delay;  // [ns] first emulated arrival - stamp (0 when lost or a duplicate offer)
  };

  Offered offer(TimeNs stamp, Payload payload, TimeNs received_at) {
    ++stats_.received;
    advance_clock(received_at);
    if (stamp < horizon_) {  // older than the duplicate window: hopelessly late
      ++stats_.late;
      ++stats_.late_copies;
      return {Fate::kLate, received_at - stamp};
    }
    // Position in the stamp-sorted window (offers come nearly in stamp order).
    std::size_t pos = seen_.size();
    while (pos > 0 && seen_[pos - 1].stamp > stamp) --pos;
    if (pos > 0 && seen_[pos - 1].stamp == stamp) {
      ++stats_.duplicate_offers;  // already decided: lost, late, pending or delivered
      return {Fate::kDuplicateOffer, 0};
    }

    const Decision d = impairment_.offer(stamp);
    if (d.lost) {
      ++stats_.lost;
      record_seen(pos, stamp, kNoArrival);  // a transport duplicate of it stays lost
      return {Fate::kLost, 0};
    }
    if (d.copies == 2) ++stats_.duplicated;
    const TimeNs deadline = stamp + params_.hold;
    TimeNs first_arrival = std::numeric_limits<TimeNs>::max();
    for (int i = 0; i < d.copies; ++i) {
      const Decision::Copy& c = d.copy[static_cast<std::size_t>(i)];
      if (c.truncated) ++stats_.truncated;
      const TimeNs arrival = std::max(stamp + c.delay, received_at);
      if (arrival > deadline) ++stats_.late_copies;
      first_arrival = std::min(first_arrival, arrival);
    }
    record_seen(pos, stamp, first_arrival);
    if (first_arrival > deadline) {
      ++stats_.late;
      return {Fate::kLate, first_arrival - stamp};
    }
    const Key key{std::max(first_arrival, deadline - params_.release_lead), stamp};
    // Usually the last to be released (the release time grows with the stamp): the
    // search from the back stops at once.
    std::size_t at = pending_.size();
    while (at > 0 && key < pending_[at - 1].key) --at;
    Pending& slot = pending_.insert_slot(at);
    slot.key = key;
    slot.payload = std::move(payload);
    return {Fate::kScheduled, first_arrival - stamp};
  }

  // The earliest scheduled release, for a real-time loop to sleep until.
  std::optional<TimeNs> next_release() const {
    if (pending_.empty()) return std::nullopt;
    return pending_.front().key.release_at;
  }

  // Appends every pending sample with release_at <= now to `out`, in stamp order.
  void release_due(TimeNs now, std::vector<Released>& out) {
    advance_clock(now);
    const std::size_t first = out.size();
    while (!pending_.empty() && pending_.front().key.release_at <= now) {
      Pending& due = pending_.front();
      out.push_back(Released{due.key.stamp, std::move(due.payload), due.key.release_at});
      pending_.pop_front();
    }
    std::sort(out.begin() + static_cast<std::ptrdiff_t>(first), out.end(),
              [](const Released& a, const Released& b) { return a.stamp < b.stamp; });
    stats_.delivered += out.size() - first;
  }

  // The caller sent `x` out at `actual` [ns] (real time): its release error (actual -
  // scheduled), and whether it left after its consumer's gate at stamp + hold. The first
  // kPastGateKept such releases are kept (past_gate()); the count covers them all.
  void record_release(const Released& x, TimeNs actual) {
    release_errors_.add(actual - x.release_at);
    keep_if_slowest(SlowRelease{x.release_at, actual - x.release_at});
    if (actual <= x.stamp + params_.hold) return;
    const bool came_in_late = x.release_at > x.stamp + params_.hold - params_.release_lead;
    ++stats_.released_past_gate;
    if (came_in_late) ++stats_.past_gate_came_in_late;
    if (past_gate_.size() < kPastGateKept) {
      past_gate_.push_back(PastGateRelease{x.stamp, x.release_at, actual, came_in_late});
    }
  }
  static constexpr std::size_t kPastGateKept = 256;
  const std::vector<PastGateRelease>& past_gate() const { return past_gate_; }
  // The kSlowestKept releases with the largest errors so far, in scheduled order. More
  // than the 1 % above the p99 of a 100 Hz link over 60 s.
  static constexpr std::size_t kSlowestKept = 64;
  std::vector<SlowRelease> slowest_releases() const {
    std::vector<SlowRelease> v = slowest_;
    std::sort(v.begin(), v.end(), [](const SlowRelease& a, const SlowRelease& b) { return a.scheduled < b.scheduled; });
    return v;
  }

  // Real time, before the first offer: the release-error histogram, the kept late
  // releases, and room for `samples` pending samples (a link holds at most hold / period
  // + 1 at once), so that neither the first release nor a new high of pending samples
  // nor a late release allocates.
  void prepare_realtime(std::size_t samples) {
    release_errors_.prepare();
    past_gate_.reserve(kPastGateKept);
    slowest_.reserve(kSlowestKept);
    pending_.reserve(samples);
  }

  LinkStats stats() const {
    LinkStats s = stats_;
    s.release_errors = release_errors_.count();
    s.release_error_min = release_errors_.min();
    s.release_error_mean = release_errors_.mean();
    s.release_error_p99 = release_errors_.p99();
    s.release_error_max = release_errors_.max();
    return s;
  }

  // For tests and monitoring: what memory is held.
  std::size_t pending_size() const { return pending_.size(); }
  std::size_t window_size() const { return seen_.size(); }

 private:
  static constexpr TimeNs kNoArrival = std::numeric_limits<TimeNs>::min();  // a lost sample

  struct Key {
    TimeNs release_at;
    TimeNs stamp;  // unique among pending samples
    bool operator<(const Key& o) const {
      return release_at != o.release_at ? release_at < o.release_at : stamp < o.stamp;
    }
  };
  struct Seen {
    TimeNs stamp;
    TimeNs arrival;      // first emulated arrival, kNoArrival if lost
    TimeNs max_arrival;  // max arrival of this and every earlier-stamped sample offered
  };

  static const LinkParams& validated(const LinkParams& p) {
    p.validate();
    return p;
  }

  // The window keeps the stamps a duplicate could still be offered for in time.
  void advance_clock(TimeNs t) {
    if (t - 2 * params_.hold <= horizon_) return;
    horizon_ = t - 2 * params_.hold;
    while (!seen_.empty() && seen_.front().stamp < horizon_) {
      forgotten_max_arrival_ = seen_.front().max_arrival;
      seen_.pop_front();
    }
  }

  // Inserts at index `pos` (stamp order) and counts the sample as reordered if its
  // arrival is out of stamp order with one offered before it.
  void record_seen(std::size_t pos, TimeNs stamp, TimeNs arrival) {
    const TimeNs before = pos == 0 ? forgotten_max_arrival_ : seen_[pos - 1].max_arrival;
    bool reordered = arrival != kNoArrival && before > arrival;
    // Rare (out-of-order offer): later-stamped samples are already in; update their
    // running max and check whether one of them arrived earlier than this one.
    for (std::size_t i = pos; i < seen_.size(); ++i) {
      Seen& later = seen_[i];
      if (later.arrival != kNoArrival && arrival != kNoArrival && later.arrival < arrival) reordered = true;
      later.max_arrival = std::max(later.max_arrival, arrival);
    }
    seen_.insert(pos, Seen{stamp, arrival, std::max(before, arrival)});
    if (reordered) ++stats_.reordered;
  }

  // A min-heap on the error, kSlowestKept at most: a release slower than the fastest
  // kept one takes its place.
  void keep_if_slowest(const SlowRelease& r) {
    const auto faster = [](const SlowRelease& a, const SlowRelease& b) { return a.error > b.error; };
    if (slowest_.size() < kSlowestKept) {
      slowest_.push_back(r);
      std::push_heap(slowest_.begin(), slowest_.end(), faster);
    } else if (r.error > slowest_.front().error) {
      std::pop_heap(slowest_.begin(), slowest_.end(), faster);
      slowest_.back() = r;
      std::push_heap(slowest_.begin(), slowest_.end(), faster);
    }
  }

  LinkParams params_;
  Impairment impairment_;
  struct Pending {
    Key key;
    Payload payload;
  };
  // Sorted by key: by scheduled release, then stamp. A ring, not a std::map: a new
  // sample nearly always goes at the back and the front is released first, so both are
  // O(1) with no tree to rebalance, and a link in steady state allocates nothing.
  RingDeque<Pending> pending_;
  RingDeque<Seen> seen_;  // offered stamps in the window, sorted
  TimeNs horizon_ = std::numeric_limits<TimeNs>::min();  // stamps below it are forgotten
  TimeNs forgotten_max_arrival_ = kNoArrival;
  LinkStats stats_;
  LatencyStats release_errors_;  // actual - scheduled release time
  std::vector<PastGateRelease> past_gate_;
  std::vector<SlowRelease> slowest_;  // heap order (keep_if_slowest)
};

}  // namespace ddmr::core
