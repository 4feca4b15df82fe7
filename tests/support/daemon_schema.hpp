// SPDX-License-Identifier: Apache-2.0
// The system tests' schema check: a real tachyd is asked for its protocol
// document (system.schema), and every line it sends a test is checked
// against that document, as the integration fixtures check theirs
// (schema_check.hpp). Clients of protocol_client get the check installed;
// raw-socket tests pass each parsed line through check_daemon_line.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "schema_check.hpp"
#include "tachy/protocol/message_check.hpp"
#include "tachy/protocol_client/client.hpp"

namespace tachy::testing {

/// The daemon's protocol document, from its own system.schema answer; throws
/// when the daemon does not give one.
inline std::shared_ptr<const nlohmann::json> fetch_daemon_schema(protocol_client::Client& client) {
  const auto answer = client.call("system.schema");
  const auto* document = std::get_if<nlohmann::json>(&answer);
  if (document == nullptr || !document->is_object() || !document->contains("$defs")) {
    throw std::runtime_error("the daemon gave no protocol schema (system.schema)");
  }
  return std::make_shared<const nlohmann::json>(*document);
}

/// Fetches the daemon's document over `client` and makes the client check
/// every later message against it; returns the document.
inline std::shared_ptr<const nlohmann::json> check_against_daemon_schema(protocol_client::Client& client) {
  auto document = fetch_daemon_schema(client);
  client.check_messages(schema_check(document));
  return document;
}

/// What in one line the daemon sent breaks `document`. `method` and `params`
/// are the request's when the test knows which request the line answers;
/// otherwise (empty method) a response is checked as the document's
/// `response` shape (its error data against the error code's schema), a
/// batch element by element, and an event against its topic's schema.
inline std::vector<protocol::schema::Violation> check_daemon_line(const nlohmann::json& document,
                                                                  std::string_view method, const nlohmann::json& params,
                                                                  const nlohmann::json& line) {
  if (line.is_array()) {
    std::vector<protocol::schema::Violation> out;
    for (std::size_t i = 0; i < line.size(); ++i) {
      for (auto& v : check_daemon_line(document, {}, nullptr, line[i])) {
        std::string where = std::to_string(i);
        where.insert(where.begin(), '/');
        where += v.where;
        out.push_back({std::move(where), std::move(v.reason)});
      }
    }
    return out;
  }
  const bool unknown_result = method.empty() && line.is_object() && line.contains("id") && !line.contains("error");
  if (!unknown_result) return protocol::check_message(document, method, params, line);
  return protocol::schema::validate(document, document["$defs"]["response"], line);
}

/// check_daemon_line as a report naming the request and each JSON pointer;
/// empty when the line keeps to the document.
inline std::string daemon_line_violations(const nlohmann::json& document, std::string_view method,
                                          const nlohmann::json& params, const nlohmann::json& line) {
  const auto violations = check_daemon_line(document, method, params, line);
  return violations.empty() ? std::string{} : schema_violation_text(std::string{method}, violations, line);
}

/// One text the daemon sent, parsed and checked against `document`: the
/// message and what is wrong with it (empty when it is JSON and keeps to the
/// document).
inline std::pair<nlohmann::json, std::string> parse_daemon_text(const nlohmann::json& document, std::string_view text,
                                                                std::string_view method, const nlohmann::json& params) {
  nlohmann::json message = nlohmann::json::parse(text, nullptr, false);
  if (message.is_discarded())
    return {std::move(message), "the daemon sent a text that is not JSON: " + std::string(text)};
  std::string broken = daemon_line_violations(document, method, params, message);
  return {std::move(message), std::move(broken)};
}

}  // namespace tachy::testing
