// Receive-side delay injection: each sample is released at arrival + delay (+ bounded jitter),
// or dropped with a given probability. Pure logic on caller-supplied times: no clocks, no DDS,
// no allocation after construction. No clock synchronisation between hosts is needed because
// only the receiver's clock is used.
#pragma once

#include <algorithm>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <vector>

namespace teleop::dds {

struct DelayConfig {
  std::int64_t delay_ns = 0;
  /// Extra delay drawn uniformly from [0, jitter_ns] per sample.
  std::int64_t jitter_ns = 0;
  /// With jitter, keep the release order equal to the arrival order (a sample never overtakes
  /// an earlier one; it waits for it), or let samples be reordered.
  bool keep_order = true;
  double loss_probability = 0.0;  ///< in [0, 1)
  std::uint64_t seed = 1;
};

template <class T>
class DelayInjector {
 public:
  /// Throws std::invalid_argument for negative times, a loss outside [0, 1) or no capacity.
  DelayInjector(const DelayConfig& config, std::size_t capacity)
      : config_(config), rng_(config.seed), capacity_(capacity) {
    if (config.delay_ns < 0 || config.jitter_ns < 0) {
      throw std::invalid_argument("delay and jitter must be >= 0");
    }
    if (!(config.loss_probability >= 0.0 && config.loss_probability < 1.0)) {
      throw std::invalid_argument("loss probability must be in [0, 1)");
    }
    if (capacity == 0) throw std::invalid_argument("delay injector capacity must be > 0");
    heap_.reserve(capacity);
  }

  /// A sample arrived at `arrival_ns`. Returns false if it was dropped (injected loss, or the
  /// pending buffer is full; both are counted).
  bool arrive(const T& sample, std::int64_t arrival_ns) {
    if (config_.loss_probability > 0.0 && uniform_(rng_) < config_.loss_probability) {
      ++dropped_loss_;
      return false;
    }
    if (heap_.size() >= capacity_) {
      ++dropped_overflow_;
      return false;
    }
    std::int64_t release = arrival_ns + config_.delay_ns;
    if (config_.jitter_ns > 0) {
      release += static_cast<std::int64_t>(uniform_(rng_) * static_cast<double>(config_.jitter_ns));
    }
    if (config_.keep_order) release = std::max(release, last_release_ns_);
    last_release_ns_ = std::max(last_release_ns_, release);
    heap_.push_back(Pending{release, next_order_++, sample});
    std::push_heap(heap_.begin(), heap_.end(), later);
    return true;
  }

  /// Releases every sample due at `now_ns`, earliest first (ties in arrival order), calling
  /// `on_release(sample, release_ns)`. Returns how many were released.
  template <class F>
  int release(std::int64_t now_ns, F&& on_release) {
    int n = 0;
    while (!heap_.empty() && heap_.front().release_ns <= now_ns) {
      std::pop_heap(heap_.begin(), heap_.end(), later);
      on_release(heap_.back().sample, heap_.back().release_ns);
      heap_.pop_back();
      ++n;
    }
    return n;
  }

  [[nodiscard]] std::size_t pending() const { return heap_.size(); }
  [[nodiscard]] std::uint64_t droppedByLoss() const { return dropped_loss_; }
  [[nodiscard]] std::uint64_t droppedByOverflow() const { return dropped_overflow_; }
  [[nodiscard]] const DelayConfig& config() const { return config_; }

 private:
  struct Pending {
    std::int64_t release_ns;
    std::uint64_t order;
    T sample;
  };
  static bool later(const Pending& a, const Pending& b) {
    return a.release_ns != b.release_ns ? a.release_ns > b.release_ns : a.order > b.order;
  }

  DelayConfig config_;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  std::size_t capacity_;
  std::vector<Pending> heap_;
  std::int64_t last_release_ns_ = INT64_MIN;
  std::uint64_t next_order_ = 0;
  std::uint64_t dropped_loss_ = 0;
  std::uint64_t dropped_overflow_ = 0;
};

}  // namespace teleop::dds
