// SPDX-License-Identifier: Apache-2.0
// Typed reader for named JSON-RPC params, used by every method handler.
//
// Pattern: a handler reads all of its params first, then calls finish() once
// and answers with the failure if there is one:
//
//   ParamReader p{request.params};
//   const double hz_rad = p.number("hz_rad");
//   const double v_rad = p.number_in("v_rad", 0.0, kPi);
//   const auto mode = p.optional_enumeration("edm_mode", kEdmModes);
//   if (auto failure = p.finish()) return *failure;
//   // only now are the values meaningful
//
// Getters never throw: a failing getter records why and returns a neutral
// value (0, false, empty), so a handler reads straight through and the client
// learns about every problem at once. finish() turns the records into one
// invalid-params failure (−32602) whose message names each field and why
// ("params.hz_rad: expected a finite number, got string"), with the same
// items in error.data.errors as {"field", "reason"}.
//
// Unknown params are rejected: finish() reports every member that no getter
// asked for as "unknown parameter". A typo such as "radius" for "radius_rad"
// would otherwise be ignored and a default used silently — for a measuring
// instrument that is a wrong result, not a convenience. Nested readers (for
// objects and arrays of objects) are checked too.
//
// Absent params and "params": {} are the same; an array ("by position") is
// refused with one error, since tachy methods take params by name. An explicit
// null for an optional param means "not given" (clients often send null for
// unset options); for a required param it is a type error.
//
// Lifetime: a reader refers to the json it was given, which must outlive it
// and every reader derived from it.
#pragma once

#include "tachy/protocol/json_rpc.hpp"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace tachy::protocol {

class ParamReader {
 public:
  /// At most this many items are listed in a failure; the message counts the rest.
  static constexpr std::size_t kMaxReportedIssues = 20;

  /// `params` as carried by Request: an object, null (absent) or anything
  /// else, which is recorded as an error.
  explicit ParamReader(const nlohmann::json& params);
  /// A reader keeps a reference: a temporary would dangle.
  explicit ParamReader(nlohmann::json&& params) = delete;

  /// A finite number (integers are accepted and converted).
  double number(std::string_view name);
  std::optional<double> optional_number(std::string_view name);
  /// A finite number in [min, max].
  double number_in(std::string_view name, double min, double max);
  std::optional<double> optional_number_in(std::string_view name, double min, double max);

  /// An integer in [min, max]. A float with an integral value (3.0, 1e3) is
  /// accepted, since some clients cannot tell them apart.
  std::int64_t integer(std::string_view name, std::int64_t min, std::int64_t max);
  std::optional<std::int64_t> optional_integer(std::string_view name, std::int64_t min, std::int64_t max);

  bool boolean(std::string_view name);
  std::optional<bool> optional_boolean(std::string_view name);

  std::string string(std::string_view name);
  std::optional<std::string> optional_string(std::string_view name);

  /// A string that must be one of `allowed`.
  std::string enumeration(std::string_view name, std::span<const std::string_view> allowed);
  std::optional<std::string> optional_enumeration(std::string_view name, std::span<const std::string_view> allowed);

  /// An array of finite numbers with min_count…max_count elements.
  std::vector<double> number_array(std::string_view name, std::size_t min_count, std::size_t max_count);
  std::optional<std::vector<double>> optional_number_array(std::string_view name, std::size_t min_count,
                                                           std::size_t max_count);

  /// A nested object, read with the returned reader (paths "params.name.field").
  ParamReader object(std::string_view name);
  std::optional<ParamReader> optional_object(std::string_view name);

  /// An array of min_count…max_count objects; one reader per element, in
  /// order (paths "params.name[i].field"). Empty when the array itself fails.
  std::vector<ParamReader> object_array(std::string_view name, std::size_t min_count, std::size_t max_count);
  std::optional<std::vector<ParamReader>> optional_object_array(std::string_view name, std::size_t min_count,
                                                                std::size_t max_count);

  /// Checks for unknown params in this reader and every reader sharing its
  /// root, then returns the failure if anything was wrong. Call it once, after
  /// all getters, normally on the root reader.
  [[nodiscard]] std::optional<RpcFailure> finish();

 private:
  struct State;
  ParamReader(std::shared_ptr<State> state, std::size_t scope);

  const nlohmann::json* lookup(std::string_view name, bool required);
  /// Looks `name` up and converts it; records the reason when that fails.
  template <class T, class Convert>
  std::optional<T> read(std::string_view name, bool required, Convert convert);
  void fail(std::string_view name, std::string reason);
  [[nodiscard]] std::string path(std::string_view name) const;
  std::size_t add_scope(const nlohmann::json* object, std::string path);
  std::vector<double> numbers_of(const nlohmann::json& value, std::string_view name, std::size_t min_count,
                                 std::size_t max_count);
  std::optional<std::size_t> array_size(const nlohmann::json& value, std::string_view name, std::string_view what,
                                        std::size_t min_count, std::size_t max_count);
  std::vector<ParamReader> read_object_array(const nlohmann::json& value, std::string_view name,
                                             std::size_t min_count, std::size_t max_count);

  std::shared_ptr<State> state_;
  std::size_t scope_ = 0;  ///< index of this reader's object in state_
};

/// The invalid-params failure for a check made after finish() (a rule
/// between fields, or a value only the method can judge), in the same shape:
/// message "params.<field>: <reason>", data.errors [{field, reason}].
/// `field` is relative to params ("target.pixel").
[[nodiscard]] RpcFailure invalid_param(std::string_view field, std::string_view reason);

}  // namespace tachy::protocol
