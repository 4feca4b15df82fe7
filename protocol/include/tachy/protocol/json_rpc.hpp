// SPDX-License-Identifier: Apache-2.0
// JSON-RPC 2.0 codec (https://www.jsonrpc.org/specification, §4–§7) for one
// NDJSON line: parsing into requests and notifications, single or batched, and
// building the responses and notifications tachy sends. No I/O.
//
// What the spec demands and this codec does:
//  - invalid JSON → one parse error (−32700) with id null (§5.1);
//  - valid JSON that is not a request object → invalid request (−32600);
//    the id is echoed when the object carries a valid one, null otherwise;
//  - an empty batch "[]" → a single invalid-request error, not an array (§6);
//  - a batch → one entry per member, invalid members as ready-made errors;
//    a batch of only notifications is answered with nothing at all (§6).
//
// Input limits (write the bound down, docs/DESIGN.md §6):
//  - nesting depth of arrays/objects ≤ ParseLimits::max_depth (default 64),
//    checked by a pre-scan before anything is built; deeper → parse error;
//  - batch members ≤ ParseLimits::max_batch_size (default 1000); more →
//    a single invalid-request error naming the limit.
//
// Numbers: a literal too large for a double (1e400) is rejected by the JSON
// parser ("number overflow") and answered with a parse error; a literal too
// small (1e-400) underflows to 0.0. NaN and Infinity are not JSON → parse
// error. Integers beyond 64 bits become doubles. Invalid UTF-8 and raw control
// characters (NUL included) → parse error.
//
// A request object may hold only "jsonrpc", "method", "params" and "id"; any
// other member is an invalid request naming it: it is nearly always a typo
// ("param", "parms") that would otherwise drop the arguments silently.
//
// Every error response carries error.data.code, a stable string: for the
// reserved codes their snake_case name ("parse_error", "invalid_params", …),
// for application errors the string of error_codes.hpp.
#pragma once

#include "tachy/protocol/error_codes.hpp"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace tachy::protocol {

/// A validated request or notification.
struct Request {
  std::string method;
  /// Object or array exactly as sent; null when "params" was absent. tachy
  /// methods take params by name; ParamReader rejects an array.
  nlohmann::json params;
  /// String, number or null; nullopt when "id" was absent (a notification,
  /// which must never be answered, not even with an error).
  std::optional<nlohmann::json> id;

  [[nodiscard]] bool is_notification() const noexcept { return !id.has_value(); }
};

/// A line or batch member that is not a valid request; `response` is the
/// complete error response the spec requires for it.
struct Rejection {
  nlohmann::json response;
};

using Incoming = std::variant<Request, Rejection>;

/// The content of one line. For a batch, one entry per member in order;
/// otherwise exactly one entry. A line that fails as a whole (invalid JSON,
/// empty or oversized batch) is not a batch: a single Rejection.
struct ParsedLine {
  bool batch = false;
  std::vector<Incoming> items;
};

struct ParseLimits {
  std::size_t max_depth = 64;         ///< nesting of arrays and objects; a batch counts one
  std::size_t max_batch_size = 1000;  ///< members of one batch
};

/// Parses one line (as produced by LineFramer, terminator stripped). Never
/// throws on any input.
[[nodiscard]] ParsedLine parse_line(std::string_view line, const ParseLimits& limits = {});

/// An error to answer a request with. `data` is an object holding at least
/// "code", the stable string; more members give details (for instrument
/// faults the instrument's own code, e.g. {"grc":1292,"grc_name":"TMC_DIST_ERROR"}).
struct RpcFailure {
  int code = static_cast<int>(RpcError::internal_error);
  std::string message;
  nlohmann::json data = nlohmann::json::object();

  /// `details` must be an object or null; its "code" member, if any, is
  /// replaced by the stable string. A non-object is kept under "detail".
  static RpcFailure rpc(RpcError error, std::string message, nlohmann::json details = nullptr);
  /// An empty message uses the table's one-line description.
  static RpcFailure app(AppError error, std::string message = {}, nlohmann::json details = nullptr);
};

/// A result value written once and carried by several answers: the
/// instrument.angles calls that meet one reading all answer with it. Copying
/// and formatting it again for each of them made such a call 17.3k
/// instructions instead of 14.1k (callgrind, 64 clients).
struct SharedResult {
  nlohmann::json value;
  std::string text;  ///< serialise(value)
};

/// What a method handler returns: the result value (its own, or one shared
/// with other answers) or a failure.
using Outcome = std::variant<nlohmann::json, RpcFailure, std::shared_ptr<const SharedResult>>;

/// `value` with its text, to be answered with more than once.
[[nodiscard]] std::shared_ptr<const SharedResult> share_result(nlohmann::json value);

/// The result value of `outcome`, or nullptr when it is a failure.
[[nodiscard]] const nlohmann::json* result_value(const Outcome& outcome) noexcept;

/// Stable string of a reserved error ("parse_error", "invalid_request", …).
[[nodiscard]] std::string_view rpc_error_code(RpcError error) noexcept;

/// {"jsonrpc":"2.0","result":result,"id":id}
[[nodiscard]] nlohmann::json make_result(const nlohmann::json& id, nlohmann::json result);

/// {"jsonrpc":"2.0","error":{"code","message","data"},"id":id}; data as in RpcFailure.
[[nodiscard]] nlohmann::json make_error(const nlohmann::json& id, RpcError error, std::string_view message,
                                        nlohmann::json data = nullptr);
[[nodiscard]] nlohmann::json make_error(const nlohmann::json& id, AppError error, std::string_view message,
                                        nlohmann::json data = nullptr);
[[nodiscard]] nlohmann::json make_error(const nlohmann::json& id, const RpcFailure& failure);

/// The response to a request that produced `outcome`.
[[nodiscard]] nlohmann::json make_response(const nlohmann::json& id, const Outcome& outcome);

/// serialise(make_response(id, outcome)) without building the envelope: the
/// wire line of a response, as the daemon sends it for every request.
[[nodiscard]] std::string serialise_response(const nlohmann::json& id, const Outcome& outcome);

/// A server event: {"jsonrpc":"2.0","method":method,"params":params}.
/// `params` must be an object or array (std::invalid_argument otherwise); null
/// omits the member.
[[nodiscard]] nlohmann::json make_notification(std::string_view method, nlohmann::json params = nullptr);

/// The answer to a LineTooLong framer event: an application error
/// "line_too_long" with id null (the request's id was discarded with it);
/// data holds "max_line_bytes" and "discarded_bytes".
[[nodiscard]] nlohmann::json make_line_too_long(std::size_t max_line_bytes, std::uint64_t discarded_bytes);

/// Combines the responses produced for one ParsedLine into what is sent:
/// nothing when there are none (notifications only), the single response for
/// a non-batch line, an array for a batch. More than one response for a
/// non-batch line is a programming error (std::invalid_argument).
[[nodiscard]] std::optional<nlohmann::json> assemble_reply(bool batch, std::vector<nlohmann::json> responses);

/// Cuts client text echoed in a message to at most max_bytes (plus a "…"
/// marking the cut) at a UTF-8 character boundary, so messages stay one short
/// line and valid UTF-8 when the input was.
[[nodiscard]] std::string truncate_utf8(std::string_view text, std::size_t max_bytes);

/// One wire line without the "\n": compact, UTF-8 (not \u-escaped), never
/// containing a raw newline. Invalid UTF-8 in strings is replaced by U+FFFD
/// instead of throwing. Non-finite doubles become null (JSON has no NaN), so
/// results must not contain them.
[[nodiscard]] std::string serialise(const nlohmann::json& message);

}  // namespace tachy::protocol
