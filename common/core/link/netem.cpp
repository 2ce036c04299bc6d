#include "core/link/netem.hpp"

#include <cmath>
#include <string>

#include "core/base/config_error.hpp"

namespace ddmr::core {

namespace {

constexpr double kMaxSeconds = 3600.0;  // [s] bound of delay, jitter, reorder_delay
// [ns] cap of a drawn delay (a Pareto tail can reach ~3e5 jitters): never a realistic
// delay, and keeps stamp + delay far from overflow.
constexpr double kMaxDrawnDelayNs = 1e15;
// The underlying delay variate stays inside (0, 1): the Pareto and normal quantiles
// are infinite at the ends.
constexpr double kUMin = 0x1.0p-53;
constexpr double kUMax = 1.0 - 0x1.0p-53;
constexpr double kSqrt2Pi = 2.5066282746310002;

const ImpairmentParams& validated(const ImpairmentParams& p) {
  p.validate();
  return p;
}

void require_seconds(double v, const char* field) {
  require(std::isfinite(v) && v >= 0.0 && v <= kMaxSeconds, field,
          "must be a finite number of seconds in [0, 3600]", v);
}
void require_probability(double v, const char* field) {
  require(std::isfinite(v) && v >= 0.0 && v <= 1.0, field, "must be a probability in [0, 1]", v);
}
void require_correlation(double v, const char* field) {
  require(std::isfinite(v) && v >= 0.0 && v < 1.0, field, "must be a correlation in [0, 1)", v);
}
// A parameter of a loss model that is not selected must keep its default.
void require_unused(bool used, double v, double default_value, const char* field, LossModel model) {
  require(used || v == default_value, field,
          std::string("is only used with loss_model: ") + to_string(model), v);
}

// Phi^-1(p) for p in (0, 1): Acklam's rational approximation (relative error 1.2e-9)
// refined by one Halley step on erfc, which brings it to near double precision.
double inverse_normal_cdf(double p) {
  static constexpr double a[] = {-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
                                 1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  static constexpr double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                                 6.680131188771972e+01,  -1.328068155288572e+01};
  static constexpr double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                                 -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
  static constexpr double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                                 3.754408661907416e+00};
  constexpr double kLow = 0.02425;
  double x;
  if (p < kLow || p > 1.0 - kLow) {
    const double q = std::sqrt(-2.0 * std::log(p < kLow ? p : 1.0 - p));
    x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
    if (p > 1.0 - kLow) x = -x;
  } else {
    const double q = p - 0.5;
    const double r = q * q;
    x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
        (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0);
  }
  const double e = 0.5 * std::erfc(-x / std::sqrt(2.0)) - p;
  const double u = e * kSqrt2Pi * std::exp(0.5 * x * x);
  return x - u / (1.0 + 0.5 * x * u);
}

// Pareto of shape 3 (tc's table) at quantile u, shifted and scaled to mean 0.
double pareto_shape(double u) { return (4.0 / 3.0) * (1.0 / std::cbrt(1.0 - u) - 1.5); }

}  // namespace

const char* to_string(DelayDistribution d) {
  switch (d) {
    case DelayDistribution::kUniform:
      return "uniform";
    case DelayDistribution::kNormal:
      return "normal";
    case DelayDistribution::kPareto:
      return "pareto";
    case DelayDistribution::kParetoNormal:
      return "paretonormal";
  }
  return "?";
}

const char* to_string(LossModel m) {
  switch (m) {
    case LossModel::kNone:
      return "none";
    case LossModel::kBernoulli:
      return "bernoulli";
    case LossModel::kGilbertElliott:
      return "gilbert_elliott";
    case LossModel::kFourState:
      return "four_state";
  }
  return "?";
}

void ImpairmentParams::validate() const {
  require_seconds(delay, "delay");
  require_seconds(jitter, "jitter");
  require_correlation(delay_correlation, "delay_correlation");
  require(distribution != DelayDistribution::kUniform || jitter <= delay, "jitter",
          "must be <= delay for the uniform distribution (a delay below 0 is impossible)", jitter);

  require_probability(loss, "loss");
  require_correlation(loss_correlation, "loss_correlation");
  require_probability(ge_p, "ge_p");
  require_probability(ge_r, "ge_r");
  require_probability(ge_h, "ge_h");
  require_probability(ge_k, "ge_k");
  require_probability(p13, "p13");
  require_probability(p31, "p31");
  require_probability(p32, "p32");
  require_probability(p23, "p23");
  require_probability(p14, "p14");
  require(p13 + p14 <= 1.0, "p14", "p13 + p14 must be <= 1", p13 + p14);
  require(p31 + p32 <= 1.0, "p32", "p31 + p32 must be <= 1", p31 + p32);

  const ImpairmentParams def;
  const bool bernoulli = loss_model == LossModel::kBernoulli;
  const bool ge = loss_model == LossModel::kGilbertElliott;
  const bool four = loss_model == LossModel::kFourState;
  require_unused(bernoulli, loss, def.loss, "loss", LossModel::kBernoulli);
  require_unused(bernoulli, loss_correlation, def.loss_correlation, "loss_correlation", LossModel::kBernoulli);
  require_unused(ge, ge_p, def.ge_p, "ge_p", LossModel::kGilbertElliott);
  require_unused(ge, ge_r, def.ge_r, "ge_r", LossModel::kGilbertElliott);
  require_unused(ge, ge_h, def.ge_h, "ge_h", LossModel::kGilbertElliott);
  require_unused(ge, ge_k, def.ge_k, "ge_k", LossModel::kGilbertElliott);
  require_unused(four, p13, def.p13, "p13", LossModel::kFourState);
  require_unused(four, p31, def.p31, "p31", LossModel::kFourState);
  require_unused(four, p32, def.p32, "p32", LossModel::kFourState);
  require_unused(four, p23, def.p23, "p23", LossModel::kFourState);
  require_unused(four, p14, def.p14, "p14", LossModel::kFourState);

  require_probability(duplicate, "duplicate");
  require_correlation(duplicate_correlation, "duplicate_correlation");
  require_probability(reorder, "reorder");
  require_correlation(reorder_correlation, "reorder_correlation");
  require_seconds(reorder_delay, "reorder_delay");

  for (std::size_t i = 0; i < episodes.size(); ++i) {
    const LinkEpisode& e = episodes[i];
    const std::string item = "episodes[" + std::to_string(i) + "]";
    require(std::isfinite(e.start) && e.start >= 0.0 && e.start <= 1e6, item + ".start",
            "must be a time in [0, 1e6] s", e.start);
    require(std::isfinite(e.duration) && e.duration > 0.0 && e.duration <= 1e6, item + ".duration",
            "must be a time in (0, 1e6] s", e.duration);
    if (e.kind == LinkEpisode::Kind::kDelay) {
      require(std::isfinite(e.extra_delay) && e.extra_delay > 0.0 && e.extra_delay <= 3600.0, item + ".extra_delay",
              "must be a time in (0, 3600] s for kind delay", e.extra_delay);
    } else {
      require(e.extra_delay == 0.0, item + ".extra_delay", "must be 0 (or absent) for kind outage", e.extra_delay);
    }
  }
}

const char* to_string(LinkEpisode::Kind k) { return k == LinkEpisode::Kind::kOutage ? "outage" : "delay"; }

void LinkParams::validate() const {
  require(hold >= 0, "hold", "must be >= 0 ns", hold);
  require(release_lead >= 0 && release_lead <= hold, "release_lead", "must be in [0, hold] ns", release_lead);
  validate_within("impairment", [this] { impairment.validate(); });
}

Impairment::Impairment(const ImpairmentParams& params, std::uint64_t seed)
    : params_(validated(params)),
      rng_(seed),
      delay_mean_ns_(params.delay * 1e9),
      jitter_ns_(params.jitter * 1e9),
      reorder_delay_ns_(seconds_to_ns(params.reorder_delay, "reorder_delay")) {
  for (const LinkEpisode& e : params_.episodes) {
    const TimeNs start = seconds_to_ns(e.start, "episodes.start");
    episodes_.push_back({e.kind, start, start + seconds_to_ns(e.duration, "episodes.duration"),
                         seconds_to_ns(e.extra_delay, "episodes.extra_delay")});
  }
  // Start every correlated stream from a fresh draw (as tc does), in a fixed order.
  last_u_ = std::clamp((static_cast<double>(rng_() >> 12) + 0.5) * 0x1.0p-52, kUMin, kUMax);
  last_loss_ = uniform() < params_.loss;
  last_duplicate_ = uniform() < params_.duplicate;
  last_reorder_ = uniform() < params_.reorder;
}

double Impairment::uniform() { return static_cast<double>(rng_() >> 11) * 0x1.0p-53; }

bool Impairment::event(double p, double rho, bool& previous) {
  if (p <= 0.0) return false;
  const double prob = previous ? p + rho * (1.0 - p) : p * (1.0 - rho);
  previous = uniform() < prob;
  return previous;
}

bool Impairment::loss_event() {
  const ImpairmentParams& q = params_;
  switch (q.loss_model) {
    case LossModel::kNone:
      return false;
    case LossModel::kBernoulli:
      return event(q.loss, q.loss_correlation, last_loss_);
    case LossModel::kGilbertElliott: {
      const bool lost = uniform() < (ge_bad_ ? 1.0 - q.ge_h : 1.0 - q.ge_k);
      if (uniform() < (ge_bad_ ? q.ge_r : q.ge_p)) ge_bad_ = !ge_bad_;
      return lost;
    }
    case LossModel::kFourState: {
      const double r = uniform();
      switch (four_state_) {
        case 1:
          if (r < q.p14) {
            four_state_ = 4;
          } else if (r < q.p14 + q.p13) {
            four_state_ = 3;
          }
          break;
        case 2:
          if (r < q.p23) four_state_ = 3;
          break;
        case 3:
          if (r < q.p32) {
            four_state_ = 2;
          } else if (r < q.p32 + q.p31) {
            four_state_ = 1;
          }
          break;
        default:  // 4: an isolated loss is followed by a delivery
          four_state_ = 1;
          break;
      }
      return four_state_ == 3 || four_state_ == 4;
    }
  }
  return false;
}

TimeNs Impairment::draw_delay(bool& truncated) {
  truncated = false;
  if (jitter_ns_ == 0.0) return static_cast<TimeNs>(std::llround(delay_mean_ns_));  // as tc: no draw
  const double fresh = (static_cast<double>(rng_() >> 12) + 0.5) * 0x1.0p-52;  // in (0, 1)
  const double rho = params_.delay_correlation;
  const double u = std::clamp((1.0 - rho) * fresh + rho * last_u_, kUMin, kUMax);
  last_u_ = u;
  double t = 0.0;
  switch (params_.distribution) {
    case DelayDistribution::kUniform:
      t = 2.0 * u - 1.0;
      break;
    case DelayDistribution::kNormal:
      t = inverse_normal_cdf(u);
      break;
    case DelayDistribution::kPareto:
      t = pareto_shape(u);
      break;
    case DelayDistribution::kParetoNormal:
      t = 0.25 * inverse_normal_cdf(u) + 0.75 * pareto_shape(u);
      break;
  }
  double d = delay_mean_ns_ + jitter_ns_ * t;
  if (d < 0.0) {
    truncated = true;
    d = 0.0;
  }
  return static_cast<TimeNs>(std::llround(std::min(d, kMaxDrawnDelayNs)));
}

Decision Impairment::offer(TimeNs stamp) {
  Decision d;
  if (loss_event()) {
    d.lost = true;
  } else {
    d.copies = event(params_.duplicate, params_.duplicate_correlation, last_duplicate_) ? 2 : 1;
    for (int i = 0; i < d.copies; ++i) {
      Decision::Copy& c = d.copy[static_cast<std::size_t>(i)];
      c.reordered = event(params_.reorder, params_.reorder_correlation, last_reorder_);
      c.delay = c.reordered ? reorder_delay_ns_ : draw_delay(c.truncated);
    }
  }
  // Episodes act on the drawn decision, so the stream itself does not depend on them.
  for (const Episode& e : episodes_) {
    if (stamp < e.start || stamp >= e.end) continue;
    if (e.kind == LinkEpisode::Kind::kOutage) {
      d = Decision{};
      d.lost = true;
    } else {
      for (int i = 0; i < d.copies; ++i) d.copy[static_cast<std::size_t>(i)].delay += e.extra_delay;
    }
  }
  return d;
}

}  // namespace ddmr::core
