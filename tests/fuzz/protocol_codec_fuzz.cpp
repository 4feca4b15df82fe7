// SPDX-License-Identifier: Apache-2.0
// The protocol codec on arbitrary bytes: NDJSON framing in arbitrary chunks,
// then JSON-RPC parsing of every line, then serialising what the daemon would
// answer; and the base64 decoder of cad.upload. Nothing may crash, throw or
// grow without bound.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include "tachy/protocol/base64.hpp"
#include "tachy/protocol/json_rpc.hpp"
#include "tachy/protocol/line_framer.hpp"

namespace {

void check(bool condition) {
  if (!condition) std::abort();
}

void parse_and_answer(std::string_view line) {
  const auto parsed = tachy::protocol::parse_line(line, {});
  check(!parsed.items.empty());
  for (const auto& item : parsed.items) {
    if (const auto* rejection = std::get_if<tachy::protocol::Rejection>(&item)) {
      // The daemon writes this line to the client: it must serialise, even
      // when the input held invalid UTF-8.
      (void)rejection->response.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    } else {
      const auto& request = std::get<tachy::protocol::Request>(item);
      (void)request.params.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
      if (request.id) (void)request.id->dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  // The first byte picks the chunk size and the line limit, so one input
  // exercises both the splitting and the line_too_long path.
  const std::size_t chunk = 1 + (data[0] & 0x1F);
  const std::size_t max_line = (data[0] & 0x80) ? 64 : tachy::protocol::LineFramer::kDefaultMaxLineBytes;
  const std::string_view bytes(reinterpret_cast<const char*>(data + 1), size - 1);

  tachy::protocol::LineFramer framer(max_line);
  std::vector<tachy::protocol::FramerEvent> events;
  auto handle = [&](const tachy::protocol::FramerEvent& event) {
    if (const auto* line = std::get_if<std::string>(&event)) {
      check(line->size() <= max_line);
      parse_and_answer(*line);
    }
  };
  for (std::size_t at = 0; at < bytes.size(); at += chunk) {
    events.clear();
    framer.feed(bytes.substr(at, chunk), events);
    for (const auto& event : events) handle(event);
    check(framer.buffered_bytes() <= max_line + 1);
  }
  if (auto last = framer.finish()) handle(*last);

  // cad.upload's payload: strict base64 has one spelling per byte string, so
  // whatever decodes encodes back to exactly the same text.
  const auto decoded = tachy::protocol::base64_decode(bytes);
  if (const auto* plain = std::get_if<std::string>(&decoded)) check(tachy::protocol::base64_encode(*plain) == bytes);
  return 0;
}
