#pragma once
// Polling wait for set-up conditions (matching): simple, and only used before the loop.
#include <chrono>
#include <thread>

namespace ddmr::dds::detail {

template <class Predicate>
bool poll_until(std::chrono::nanoseconds timeout, Predicate ready) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!ready()) {
    if (std::chrono::steady_clock::now() >= deadline) return ready();
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

}  // namespace ddmr::dds::detail
