#pragma once
// Status and Result: how pure pomnet code reports failure without exceptions.
// Setup code that cannot continue throws instead; each seam translates once.

#include <optional>
#include <string>
#include <utility>
#include <variant>

namespace pomnet {

struct [[nodiscard]] Status {
  std::string message;  // empty when ok; otherwise names what failed and where

  static Status ok_status() { return {}; }
  static Status error(std::string what) { return Status{std::move(what)}; }
  bool ok() const { return message.empty(); }
  explicit operator bool() const { return ok(); }
};

// A value or the Status saying why there is none.
template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : state_(std::move(value)) {}                  // NOLINT: implicit by design
  Result(Status error) : state_(std::move(error)) {}             // NOLINT: implicit by design

  bool ok() const { return std::holds_alternative<T>(state_); }
  explicit operator bool() const { return ok(); }
  const T& value() const& { return std::get<T>(state_); }
  T& value() & { return std::get<T>(state_); }
  T&& value() && { return std::get<T>(std::move(state_)); }
  const T& operator*() const& { return value(); }
  T& operator*() & { return value(); }
  const T* operator->() const { return &value(); }
  T* operator->() { return &value(); }
  // The error; an ok Status when there is a value.
  Status status() const { return ok() ? Status::ok_status() : std::get<Status>(state_); }
  const std::string& error() const { return std::get<Status>(state_).message; }

 private:
  std::variant<T, Status> state_;
};

}  // namespace pomnet
