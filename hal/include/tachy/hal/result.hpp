// SPDX-License-Identifier: Apache-2.0
// A value or a typed instrument error: what every HAL operation completes with.
#pragma once

#include <utility>
#include <variant>

#include "tachy/hal/error.hpp"

namespace tachy::hal {

/// The value of operations that return nothing but success.
struct Done {};

/// `E` is hal::Error for HAL operations; other layers (the GeoCOM codec's
/// decode errors) reuse the same shape with their own error type.
template <typename T, typename E = Error>
class Result {
 public:
  Result(T value) : state_(std::move(value)) {}      // NOLINT: implicit by design
  Result(E error) : state_(std::move(error)) {}  // NOLINT: implicit by design

  bool ok() const { return std::holds_alternative<T>(state_); }
  explicit operator bool() const { return ok(); }

  /// Precondition: ok().
  const T& value() const& { return std::get<T>(state_); }
  T& value() & { return std::get<T>(state_); }
  T&& value() && { return std::get<T>(std::move(state_)); }
  const T& operator*() const& { return value(); }
  const T* operator->() const { return &value(); }

  /// Precondition: !ok().
  const E& error() const { return std::get<E>(state_); }

 private:
  std::variant<T, E> state_;
};

}  // namespace tachy::hal
