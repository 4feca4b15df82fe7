// SPDX-License-Identifier: Apache-2.0
// The GeoCOM codec on arbitrary lines: what the driver does with every reply
// an instrument (or a noisy serial line) can send — decode it, check its
// value count, read each value as every type — and what the emulator does
// with every request line. Nothing may crash, throw or read out of bounds.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "tachy/geocom/codec.hpp"

namespace {

void check(bool condition) {
  if (!condition) std::abort();
}

void read_every_value(const tachy::geocom::Reply& reply) {
  for (std::size_t i = 0; i <= reply.size(); ++i) {
    (void)reply.int_at(i);
    (void)reply.bool_at(i);
    (void)reply.byte_at(i);
    (void)reply.string_at(i);
    const auto d = reply.double_at(i);
    // A missing value is an error, never a silent zero.
    if (i == reply.size()) check(!d);
  }
  tachy::geocom::ValueReader reader(reply);
  for (std::size_t i = 0; i < reply.size() + 1; ++i) (void)reader.next_double();
  check(!reader.ok());  // one read more than there are values
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view line(reinterpret_cast<const char*>(data), size);
  if (auto reply = tachy::geocom::decode_reply(line)) {
    read_every_value(reply.value());
    for (std::size_t expected = 0; expected < 4; ++expected) {
      const auto problem = tachy::geocom::check_value_count(reply.value(), expected);
      check(problem.has_value() == (reply.value().size() < expected));
    }
  }
  if (auto request = tachy::geocom::decode_request(line)) {
    const auto& r = request.value();
    // An answer echoes the transaction id. Ids outside 0…32767 decode (the
    // emulator then wraps or ignores them, as instruments do) but cannot be
    // encoded: encode_reply refuses them with EncodeError.
    const bool trid_in_range = !r.trid || (*r.trid >= 0 && *r.trid <= tachy::geocom::kMaxTransactionId);
    if (!trid_in_range) return 0;
    const auto answer = tachy::geocom::encode_reply(0, r.trid, 0, {});
    // What it sends decodes to the same transaction id (when it decodes at
    // all: a trid beyond the protocol's range is the emulator's to refuse).
    if (auto back = tachy::geocom::decode_reply(answer)) check(back.value().trid.value_or(0) == r.trid.value_or(0));
  }
  (void)tachy::geocom::split_tokens(line);
  return 0;
}
