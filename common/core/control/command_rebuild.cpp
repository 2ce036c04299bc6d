#include "core/control/command_rebuild.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace ddmr::core {

CommandRebuild::CommandRebuild(double k1, double k2, const Precompensator& g, TimeNs tau_down, TimeNs inner,
                               TimeNs memory)
    : k1_(k1), k2_(k2), g_(g), tau_down_(tau_down), inner_(inner) {
  if (inner <= 0 || tau_down < 0 || memory < 0) {
    throw std::invalid_argument("command rebuild: needs an inner period > 0, tau_down >= 0 and memory >= 0");
  }
  const int n = g.model().realization().order();
  if (n > kMaxCarriedModelOrder) {
    throw std::invalid_argument("command rebuild: a command carries a reference model of order at most " +
                                std::to_string(kMaxCarriedModelOrder));
  }
  ring_.assign(static_cast<std::size_t>(memory / inner + 2), Recorded{});
  for (Moving* m : {&now_, &delayed_, &now_rest_, &delayed_rest_}) m->x = Eigen::VectorXd::Zero(n);
  scratch_ = Eigen::VectorXd::Zero(n);
  step_over(inner);
}

void CommandRebuild::record(TimeNs at, const DelayedHeading& psi) {
  if (newest_ < 0) origin_ = at;
  newest_ = (at - origin_) / inner_;
  latest_ = Recorded{psi.psi5, psi.psi6, psi.phi_ddot};
  ring_[static_cast<std::size_t>(newest_ % static_cast<std::int64_t>(ring_.size()))] = latest_;
}

bool CommandRebuild::heading_at(TimeNs b, double& psi5, double& psi6) const {
  // The recorded step at or just before b; before the first record, the first one.
  const std::int64_t k = b < origin_ ? 0 : std::min<std::int64_t>((b - origin_) / inner_, newest_);
  if (newest_ < 0 || newest_ - k >= static_cast<std::int64_t>(ring_.size())) return false;
  const Recorded& r = ring_[static_cast<std::size_t>(k % static_cast<std::int64_t>(ring_.size()))];
  const double d = to_seconds(b - (origin_ + k * inner_));  // |d| within an inner period
  psi5 = r.psi5 + d * (r.psi6 + 0.5 * d * r.phi_ddot);
  psi6 = r.psi6 + d * r.phi_ddot;
  return true;
}

const ZohDiscretization& CommandRebuild::step_over(TimeNs dt) {
  for (const CachedStep& c : steps_) {
    if (c.dt == dt) return c.zoh;
  }
  // Slot 0 keeps the whole inner step (the constructor's); the others take turns.
  CachedStep& slot = steps_[steps_[0].dt < 0 ? 0 : 1 + next_evicted_++ % (steps_.size() - 1)];
  slot.dt = dt;
  slot.zoh = discretize_zoh(g_.model().realization(), to_seconds(dt));
  return slot.zoh;
}

void CommandRebuild::move(Moving& m, const ModelPoint& carried, TimeNs from, TimeNs to) {
  const auto apply_due = [&](TimeNs t) {
    while (m.next_change < carried.change_count && carried.changes[static_cast<std::size_t>(m.next_change)].after <= t) {
      m.input = carried.changes[static_cast<std::size_t>(m.next_change)].input;
      ++m.next_change;
    }
  };
  apply_due(from);
  while (from < to) {
    TimeNs end = to;
    if (m.next_change < carried.change_count) {
      end = std::min(end, carried.changes[static_cast<std::size_t>(m.next_change)].after);
    }
    const ZohDiscretization& step = step_over(end - from);
    scratch_.noalias() = step.Phi * m.x;
    m.x = scratch_ + step.Gamma * m.input;
    from = end;
    apply_due(from);
  }
}

void CommandRebuild::anchor(TimeNs stamp, const CommandSample& c) {
  anchored_ = true;
  anchor_stamp_ = stamp;
  cursor_ = 0;
  if (!heading_at(stamp + tau_down_, base5_, base6_)) {
    ++late_bases_;
    base5_ = latest_.psi5;
    base6_ = latest_.psi6;
  }
  const int n = static_cast<int>(now_.x.size());
  model_usable_ = c.reference_now.order == n && c.reference_delayed.order == n;
  if (!model_usable_) {
    ++foreign_models_;
    return;
  }
  const auto load = [n](Moving& m, const ModelPoint& p) {
    for (int i = 0; i < n; ++i) m.x(i) = p.x[static_cast<std::size_t>(i)];
    m.input = p.input;
    m.next_change = 0;
  };
  load(now_, c.reference_now);
  load(delayed_, c.reference_delayed);
  g_anchor_ = g_.value(now_.x, now_.input, delayed_.x, delayed_.input);
}

double CommandRebuild::w2_tilde(TimeNs at, TimeNs stamp, const CommandSample& c) {
  if (!anchored_ || stamp != anchor_stamp_) anchor(stamp, c);
  double g_change = 0.0;
  if (model_usable_) {
    // Whole inner steps on the kept states (the cursor only moves forward), the rest of the
    // way on copies.
    const TimeNs target = at - tau_down_ - anchor_stamp_;
    const TimeNs grid = (target / inner_) * inner_;
    if (grid > cursor_) {
      move(now_, c.reference_now, cursor_, grid);
      move(delayed_, c.reference_delayed, cursor_, grid);
      cursor_ = grid;
    }
    now_rest_ = now_;  // same sizes: Eigen copies in place, no allocation
    delayed_rest_ = delayed_;
    move(now_rest_, c.reference_now, cursor_, target);
    move(delayed_rest_, c.reference_delayed, cursor_, target);
    g_change = g_.value(now_rest_.x, now_rest_.input, delayed_rest_.x, delayed_rest_.input) - g_anchor_;
  }
  return c.w2_tilde + k1_ * (latest_.psi5 - base5_) + k2_ * (latest_.psi6 - base6_) + g_change;
}

}  // namespace ddmr::core
