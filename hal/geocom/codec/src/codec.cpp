// SPDX-License-Identifier: Apache-2.0
#include "tachy/geocom/codec.hpp"

#include <fmt/format.h>
#include <limits>

#include "tachy/geocom/crc16.hpp"

namespace tachy::geocom {
namespace {

constexpr std::string_view kRequestPrefix = "%R1Q,";
constexpr std::string_view kReplyPrefix = "%R1P,";

DecodeError error(DecodeErrorKind kind, std::string message) { return DecodeError{kind, std::move(message)}; }

/// The part of a line both directions share: prefix, 1–3 header integers
/// (first, trid, crc), ':' and the body. Verifies the checksum when present.
struct Frame {
  int first = 0;
  std::optional<int> trid;
  std::optional<std::uint16_t> crc;
  bool crc_ok = true;
  std::string_view body;
};

Decoded<int> parse_header_int(std::string_view token, std::string_view what) {
  // Decimal only: the header is never hex in the manuals' examples.
  const auto parsed = parse_int(token);
  const bool decimal = token.size() < 2 || (token[1] != 'x' && token[1] != 'X');
  if (!parsed || !decimal || *parsed < std::numeric_limits<int>::min() || *parsed > std::numeric_limits<int>::max()) {
    return error(DecodeErrorKind::bad_header, fmt::format("{} '{}' is not a decimal integer", what, token));
  }
  return static_cast<int>(*parsed);
}

Decoded<Frame> decode_frame(std::string_view raw, std::string_view prefix, std::string_view first_name) {
  if (raw.size() > kMaxLineLength) {
    return error(DecodeErrorKind::line_too_long,
                 fmt::format("line of {} bytes exceeds the {}-byte limit", raw.size(), kMaxLineLength));
  }
  const std::string_view line = strip_terminators(raw);
  if (line.empty()) return error(DecodeErrorKind::empty_line, "empty line");
  if (line.substr(0, prefix.size()) != prefix) {
    return error(DecodeErrorKind::bad_prefix,
                 fmt::format("line does not start with '{}': '{}'", prefix, line.substr(0, 16)));
  }
  const auto colon = line.find(':');
  if (colon == std::string_view::npos) {
    return error(DecodeErrorKind::missing_colon, "no ':' between the header and the parameters");
  }
  const std::string_view header = line.substr(prefix.size(), colon - prefix.size());
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  while (true) {
    const auto comma = header.find(',', start);
    fields.push_back(header.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  if (fields.size() > 3) {
    return error(DecodeErrorKind::bad_header, fmt::format("header '{}' has more than 3 fields", header));
  }
  Frame frame;
  const auto first = parse_header_int(fields[0], first_name);
  if (!first) return first.error();
  frame.first = *first;
  if (fields.size() >= 2) {
    const auto trid = parse_header_int(fields[1], "transaction id");
    if (!trid) return trid.error();
    frame.trid = *trid;
  }
  if (fields.size() == 3) {
    const auto crc = parse_header_int(fields[2], "checksum");
    if (!crc) return crc.error();
    if (*crc < 0 || *crc > 0xFFFF) {
      return error(DecodeErrorKind::bad_header, fmt::format("checksum {} is not 16-bit", *crc));
    }
    frame.crc = static_cast<std::uint16_t>(*crc);
    // The checksum covers the line without its own ",<crc>" field.
    const std::size_t crc_field_start = prefix.size() + (fields[2].data() - header.data()) - 1;
    std::string covered(line.substr(0, crc_field_start));
    covered += line.substr(colon);
    frame.crc_ok = crc16_arc(covered) == *frame.crc;
  }
  frame.body = line.substr(colon + 1);
  return frame;
}

std::string encode_frame(std::string_view prefix, int first, std::optional<int> trid, const std::vector<Param>& items,
                         std::optional<int> leading_item, const EncodeOptions& options) {
  std::string body;
  const auto append = [&body](const std::string& token) {
    if (!body.empty()) body += ',';
    body += token;
  };
  if (leading_item) append(encode_int(*leading_item));
  for (const auto& item : items) append(encode_param(item, options.double_digits));
  std::string line(prefix);
  line += encode_int(first);
  if (options.with_crc) {
    const int id = trid.value_or(0);
    std::string covered = line + ',' + encode_int(id) + ':' + body;
    line += fmt::format(",{},{}:", id, crc16_arc(covered));
  } else {
    if (trid) line += ',' + encode_int(*trid);
    line += ':';
  }
  line += body;
  std::string out = options.leading_lf ? "\n" : "";
  out += line;
  out += "\r\n";
  if (out.size() > kMaxLineLength) {
    throw EncodeError(fmt::format("GeoCOM line of {} bytes exceeds the {}-byte limit", out.size(), kMaxLineLength));
  }
  return out;
}

void check_trid(std::optional<int> trid) {
  if (trid && (*trid < 0 || *trid > kMaxTransactionId)) {
    throw EncodeError(fmt::format("transaction id {} is outside 0…{}", *trid, kMaxTransactionId));
  }
}

}  // namespace

std::string_view strip_terminators(std::string_view line) {
  while (!line.empty() && line.front() == '\n') line.remove_prefix(1);
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.remove_suffix(1);
  return line;
}

Decoded<std::vector<std::string>> split_tokens(std::string_view list) {
  std::vector<std::string> tokens;
  if (list.empty()) return tokens;
  std::string current;
  bool in_string = false;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const char c = list[i];
    if (in_string) {
      current += c;
      if (c == '\\' && i + 1 < list.size()) {
        current += list[++i];
      } else if (c == '"') {
        in_string = false;
      }
    } else if (c == ',') {
      tokens.push_back(std::move(current));
      current.clear();
    } else {
      if (c == '"') in_string = true;
      current += c;
    }
  }
  if (in_string) return error(DecodeErrorKind::bad_token, fmt::format("unterminated string in '{}'", list));
  tokens.push_back(std::move(current));
  return tokens;
}

std::string encode_request(int rpc, std::optional<int> trid, const std::vector<Param>& params,
                           const EncodeOptions& options) {
  if (rpc < 0) throw EncodeError(fmt::format("RPC number {} is negative", rpc));
  check_trid(trid);
  return encode_frame(kRequestPrefix, rpc, trid, params, std::nullopt, options);
}

std::string encode_reply(int rc_com, std::optional<int> trid, int rc, const std::vector<Param>& values,
                         const EncodeOptions& options) {
  check_trid(trid);
  return encode_frame(kReplyPrefix, rc_com, trid.value_or(0), values, rc, options);
}

Decoded<Reply> decode_reply(std::string_view line) {
  auto frame = decode_frame(line, kReplyPrefix, "rc_com");
  if (!frame) return frame.error();
  if (!frame->crc_ok) {
    return error(DecodeErrorKind::bad_checksum, fmt::format("reply checksum {} does not match the line", *frame->crc));
  }
  auto tokens = split_tokens(frame->body);
  if (!tokens) return tokens.error();
  if ((tokens->empty() || tokens->front().empty()) && frame->first != 0) {
    // A failed exchange may carry nothing after ':'; its rc is the COM code.
    Reply reply;
    reply.rc_com = frame->first;
    reply.trid = frame->trid;
    reply.crc = frame->crc;
    reply.rc = frame->first;
    return reply;
  }
  if (tokens->empty() || tokens->front().empty()) {
    return error(DecodeErrorKind::missing_rc, "reply has no return code after ':'");
  }
  const auto rc = parse_header_int(tokens->front(), "return code");
  if (!rc) return error(DecodeErrorKind::missing_rc, rc.error().message);
  Reply reply;
  reply.rc_com = frame->first;
  reply.trid = frame->trid;
  reply.crc = frame->crc;
  reply.rc = *rc;
  reply.values.assign(std::make_move_iterator(tokens->begin() + 1), std::make_move_iterator(tokens->end()));
  return reply;
}

Decoded<Request> decode_request(std::string_view line) {
  auto frame = decode_frame(line, kRequestPrefix, "RPC number");
  if (!frame) return frame.error();
  if (frame->first < 0) return error(DecodeErrorKind::bad_header, "RPC number is negative");
  auto tokens = split_tokens(frame->body);
  if (!tokens) return tokens.error();
  Request request;
  request.rpc = frame->first;
  request.trid = frame->trid;
  request.crc = frame->crc;
  request.crc_ok = frame->crc_ok;
  request.params = std::move(*tokens);
  return request;
}

std::optional<DecodeError> check_value_count(const Reply& reply, std::size_t expected) {
  if (reply.values.size() >= expected) return std::nullopt;
  return error(DecodeErrorKind::too_few_values,
               fmt::format("reply carries {} value(s) after rc {}, {} expected", reply.values.size(), reply.rc,
                           expected));
}

namespace {
template <typename T, typename Parse>
Decoded<T> value_at(const Reply& reply, std::size_t i, Parse parse) {
  if (i >= reply.values.size()) {
    return error(DecodeErrorKind::missing_value,
                 fmt::format("value {} requested, the reply carries {}", i, reply.values.size()));
  }
  auto parsed = parse(reply.values[i]);
  if (!parsed) return error(parsed.error().kind, fmt::format("value {}: {}", i, parsed.error().message));
  return std::move(parsed).value();
}
}  // namespace

Decoded<std::int64_t> Reply::int_at(std::size_t i) const { return value_at<std::int64_t>(*this, i, parse_int); }
Decoded<bool> Reply::bool_at(std::size_t i) const { return value_at<bool>(*this, i, parse_bool); }
Decoded<double> Reply::double_at(std::size_t i) const { return value_at<double>(*this, i, parse_double); }
Decoded<std::uint8_t> Reply::byte_at(std::size_t i) const { return value_at<std::uint8_t>(*this, i, parse_byte); }
Decoded<std::string> Reply::string_at(std::size_t i) const {
  return value_at<std::string>(*this, i, parse_string);
}

template <typename T, typename Parse>
T ValueReader::next(Parse parse) {
  if (error_) return T{};
  auto parsed = value_at<T>(reply_, index_++, parse);
  if (!parsed) {
    error_ = parsed.error();
    return T{};
  }
  return std::move(parsed).value();
}

std::int64_t ValueReader::next_int() { return next<std::int64_t>(parse_int); }
bool ValueReader::next_bool() { return next<bool>(parse_bool); }
double ValueReader::next_double() { return next<double>(parse_double); }
std::uint8_t ValueReader::next_byte() { return next<std::uint8_t>(parse_byte); }
std::string ValueReader::next_string() { return next<std::string>(parse_string); }

}  // namespace tachy::geocom
