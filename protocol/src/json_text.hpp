// SPDX-License-Identifier: Apache-2.0
// One JSON text (a request line) into an nlohmann document, with RapidJSON's
// SAX reader doing the lexing.
//
// Why not nlohmann's own parser: on tachyd's request path its lexer and
// parser were 6.7k of the 26.2k instructions per system.ping (callgrind,
// 64 clients; docs/results.md, "The request path"); RapidJSON's reader reads
// the same line for a fraction of that, and the document tachyd's methods
// take stays nlohmann's. What json::parse accepts, this accepts, and it
// builds the same document (tests/unit/protocol/json_text_test.cpp compares
// the two on generated and hand-picked texts); the error messages are ours.
//
// Also found while building: the first member name that occurs twice in one
// object (the object being built is its own set of names).
#pragma once

#include "tachy/protocol/json_rpc.hpp"

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <string_view>

namespace tachy::protocol::detail {

struct JsonTextResult {
  /// What is wrong with the text, ending with "at byte N" (1-based); nullopt
  /// when it is one well-formed JSON value.
  std::optional<std::string> error;
  std::optional<std::string> first_duplicate;  ///< a member name repeated within one object
};

/// Parses `text` into `document` (left in an unspecified state on error).
/// The caller bounds nesting depth and rejects NUL bytes first (the reader
/// recurses per level and reads NUL as the end of the text).
[[nodiscard]] JsonTextResult parse_json_text(std::string_view text, nlohmann::json& document);

/// The request, when `text` is one plain, valid request: an object holding
/// "jsonrpc": "2.0", a string "method", optionally an "id" (string, number or
/// null) and "params" (object or array), and nothing else, with no name
/// repeated in any object. Otherwise nullopt, and the caller reads the line
/// with parse_json_text to say what it is. Nearly every line is such a
/// request, so this is the fast path: one pass, no document for the envelope.
/// The same caller duties as parse_json_text.
[[nodiscard]] std::optional<Request> read_plain_request(std::string_view text);

}  // namespace tachy::protocol::detail
