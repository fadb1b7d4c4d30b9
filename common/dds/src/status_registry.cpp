#include "pomnet/dds/status_registry.hpp"

namespace pomnet::dds {

StatusCounter& StatusRegistry::counter(std::string_view name) {
  std::lock_guard lock(mutex_);
  auto it = counters_.find(name);
  if (it == counters_.end()) {
    it = counters_.emplace(std::string(name), std::make_unique<StatusCounter>()).first;
  }
  return *it->second;
}

StatusGauge& StatusRegistry::gauge(std::string_view name) {
  std::lock_guard lock(mutex_);
  auto it = gauges_.find(name);
  if (it == gauges_.end()) it = gauges_.emplace(std::string(name), std::make_unique<StatusGauge>()).first;
  return *it->second;
}

std::uint64_t StatusRegistry::counter_value(std::string_view name) const {
  std::lock_guard lock(mutex_);
  auto it = counters_.find(name);
  return it == counters_.end() ? 0 : it->second->value();
}

double StatusRegistry::gauge_value(std::string_view name) const {
  std::lock_guard lock(mutex_);
  auto it = gauges_.find(name);
  return it == gauges_.end() ? 0 : it->second->value();
}

void StatusRegistry::add_error(std::string message) {
  std::lock_guard lock(mutex_);
  errors_.push_back(std::move(message));
  while (errors_.size() > kMaxErrors) errors_.pop_front();
}

void StatusRegistry::set_state(std::string state) {
  std::lock_guard lock(mutex_);
  state_ = std::move(state);
}

std::string StatusRegistry::state() const {
  std::lock_guard lock(mutex_);
  return state_;
}

StatusSnapshot StatusRegistry::snapshot() const {
  StatusSnapshot s;
  std::lock_guard lock(mutex_);
  for (const auto& [name, c] : counters_) s.counters.emplace_back(name, c->value());
  for (const auto& [name, g] : gauges_) s.gauges.emplace_back(name, g->value());
  s.errors.assign(errors_.begin(), errors_.end());
  s.state = state_;
  s.queue_depth = queue_depth_.load();
  return s;
}

}  // namespace pomnet::dds
