// SPDX-License-Identifier: Apache-2.0
#include "json_text.hpp"

#include <fmt/format.h>
#include <rapidjson/reader.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <utility>
#include <vector>

namespace tachy::protocol::detail {
namespace {

using nlohmann::json;

/// Strings are checked for UTF-8 as they are read and decoded in place, in a
/// copy of the line (kParseInsituFlag: no copying into the reader's stack);
/// numbers come as their literal so they are converted by nlohmann's rules
/// (below), not RapidJSON's. In place, the reader never uses its stack at
/// all, which also keeps clear of that stack's first use, undefined
/// behaviour in this RapidJSON (a null pointer plus an offset,
/// internal/stack.h:117, found by the protocol_codec fuzz target).
constexpr unsigned kReadFlags =
    rapidjson::kParseInsituFlag | rapidjson::kParseValidateEncodingFlag | rapidjson::kParseNumbersAsStringsFlag;

/// The decimal exponent of a number literal's leading digit (0.001e3 → 0),
/// near enough to tell a value too large for a double from one too small:
/// they lie more than 600 orders of magnitude apart.
long long leading_digit_exponent(std::string_view literal) {
  const std::size_t exponent_at = literal.find_first_of("eE");
  const std::string_view mantissa = literal.substr(0, exponent_at);
  const std::size_t point = std::min(mantissa.find('.'), mantissa.size());
  const std::size_t leading = mantissa.find_first_of("123456789");
  if (leading == std::string_view::npos) return 0;  // zero is never out of range
  long long exponent = leading < point ? static_cast<long long>(point - leading) - 1
                                       : -static_cast<long long>(leading - point);
  if (exponent_at != std::string_view::npos) {
    const char* first = literal.data() + exponent_at + 1;
    if (*first == '+') ++first;  // from_chars reads no plus sign
    long long explicit_exponent = 0;
    const auto [end, ec] = std::from_chars(first, literal.data() + literal.size(), explicit_exponent);
    (void)end;
    // An exponent beyond long long is beyond any double either way.
    if (ec == std::errc::result_out_of_range) return *first == '-' ? -1'000'000 : 1'000'000;
    exponent += explicit_exponent;
  }
  return exponent;
}

/// Converts a number literal (already checked against JSON's grammar) by
/// nlohmann's rules: an integer literal is an int64 when negative, a uint64
/// otherwise, and a double when it fits neither; a double that overflows is
/// an error (the message), one that underflows reads as zero.
std::optional<std::string> convert_number(std::string_view literal, json& out) {
  const char* first = literal.data();
  const char* last = first + literal.size();
  if (literal.find_first_of(".eE") == std::string_view::npos) {
    if (literal.front() == '-') {
      std::int64_t value = 0;
      if (const auto [end, ec] = std::from_chars(first, last, value); ec == std::errc{} && end == last) {
        out = value;
        return std::nullopt;
      }
    } else {
      std::uint64_t value = 0;
      if (const auto [end, ec] = std::from_chars(first, last, value); ec == std::errc{} && end == last) {
        out = value;
        return std::nullopt;
      }
    }
  }
  double value = 0.0;
  const auto [end, ec] = std::from_chars(first, last, value);
  if (ec == std::errc::result_out_of_range) {
    if (leading_digit_exponent(literal) > 0) return fmt::format("number overflow parsing '{}'", literal);
    value = literal.front() == '-' ? -0.0 : 0.0;
  } else if (ec != std::errc{} || end != last) {
    return fmt::format("unreadable number '{}'", literal);  // the reader checked the grammar
  }
  out = value;
  return std::nullopt;
}

/// RapidJSON writes a lone \uDC00…\uDFFF escape as the (invalid) UTF-8 of
/// that surrogate; json::parse refuses it, and so does this.
bool has_lone_surrogate(const char* text, std::size_t length) {
  const char* end = text + length;
  for (const char* at = text; (at = static_cast<const char*>(std::memchr(at, '\xED', end - at))) != nullptr; ++at) {
    if (at + 1 < end && (static_cast<unsigned char>(at[1]) & 0xE0U) == 0xA0U) return true;
  }
  return false;
}

constexpr std::string_view kLoneSurrogate = "a \\u escape of a lone UTF-16 surrogate (U+D800..U+DFFF) in a string";

/// Builds the document from the reader's events. Pointers in open_ stay
/// valid: an open container is always the last thing added to its parent,
/// and nothing is added to the parent until it closes.
class DocumentBuilder : public rapidjson::BaseReaderHandler<rapidjson::UTF8<>, DocumentBuilder> {
 public:
  using SizeType = rapidjson::SizeType;

  explicit DocumentBuilder(json& root) : root_(root) {}

  // With kParseNumbersAsStringsFlag numbers come only as RawNumber; the base
  // sends the typed number events, never sent, here.
  bool Default() { return stop("a number event the reader was told not to send"); }
  bool Null() { return place(nullptr); }
  bool Bool(bool value) { return place(value); }
  bool RawNumber(const Ch* text, SizeType length, bool /*copy*/) {
    json value;
    if (auto problem = convert_number(std::string_view(text, length), value)) return stop(std::move(*problem));
    return place(std::move(value));
  }
  bool String(const Ch* text, SizeType length, bool /*copy*/) {
    if (has_lone_surrogate(text, length)) return stop(std::string{kLoneSurrogate});
    return place(json(std::string(text, length)));
  }
  bool StartObject() {
    place(json::value_t::object);
    open_.push_back(last_);
    return true;
  }
  bool Key(const Ch* text, SizeType length, bool /*copy*/) {
    if (has_lone_surrogate(text, length)) return stop(std::string{kLoneSurrogate});
    auto& members = open_.back()->get_ref<json::object_t&>();
    auto [member, inserted] = members.try_emplace(std::string(text, length));
    if (!inserted && !first_duplicate_) first_duplicate_ = member->first;
    member_ = &member->second;  // a repeated name's value replaces the first, as json::parse does
    return true;
  }
  bool EndObject(SizeType /*members*/) {
    open_.pop_back();
    return true;
  }
  bool StartArray() {
    place(json::value_t::array);
    open_.push_back(last_);
    return true;
  }
  bool EndArray(SizeType /*elements*/) {
    open_.pop_back();
    return true;
  }

  /// Why the builder stopped the reader (a problem the reader does not see).
  const std::string& stop_reason() const { return stop_reason_; }
  std::optional<std::string>& first_duplicate() { return first_duplicate_; }
  bool found_duplicate() const { return first_duplicate_.has_value(); }

 private:
  // Puts a value where the reader is: the root, the next element of the
  // innermost open array, or the member whose name came last. Always true,
  // so a value event can return it.
  bool place(json value) {
    if (open_.empty()) {
      root_ = std::move(value);
      last_ = &root_;
      return true;
    }
    json& parent = *open_.back();
    if (parent.is_array()) {
      auto& elements = parent.get_ref<json::array_t&>();
      elements.push_back(std::move(value));
      last_ = &elements.back();
      return true;
    }
    *member_ = std::move(value);
    last_ = member_;
    return true;
  }

  bool stop(std::string reason) {
    stop_reason_ = std::move(reason);
    return false;
  }

  json& root_;
  std::vector<json*> open_;  ///< objects and arrays being filled, innermost last
  json* member_ = nullptr;   ///< the value slot of the last key in the innermost object
  json* last_ = nullptr;     ///< the value placed last
  std::optional<std::string> first_duplicate_;
  std::string stop_reason_;
};

/// Reads a line that is one plain request straight into a Request: the
/// envelope's members go to their fields, and only "params" is built as a
/// document. It gives up (returns false, which stops the reader) at the
/// first thing a plain request does not hold: a batch, an unknown or
/// repeated member, a member of the wrong type, a second "jsonrpc" value,
/// anything the reader or the document builder refuses. The caller then
/// reads the line the general way, which says what is wrong, so this path
/// decides nothing that path would decide differently.
class RequestReader : public rapidjson::BaseReaderHandler<rapidjson::UTF8<>, RequestReader> {
 public:
  using SizeType = rapidjson::SizeType;

  explicit RequestReader(Request& request) : request_(request), params_(request.params) {}

  bool Default() { return false; }  // the typed number events, never sent (see DocumentBuilder)
  bool Null() {
    if (in_params()) return params_.Null();
    return id_value(nullptr);
  }
  bool Bool(bool value) { return in_params() && params_.Bool(value); }  // no envelope member is a boolean
  bool RawNumber(const Ch* text, SizeType length, bool copy) {
    if (in_params()) return params_.RawNumber(text, length, copy);
    json value;
    if (convert_number(std::string_view(text, length), value)) return false;
    return id_value(std::move(value));
  }
  bool String(const Ch* text, SizeType length, bool copy) {
    if (in_params()) return params_.String(text, length, copy);
    if (has_lone_surrogate(text, length)) return false;
    const std::string_view value(text, length);
    switch (member_) {
      case Member::jsonrpc:
        return value == "2.0";
      case Member::method:
        request_.method.assign(value);
        return true;
      case Member::id:
        return id_value(json(std::string(value)));
      default:
        return false;
    }
  }
  bool StartObject() {
    if (in_params()) {
      ++params_depth_;
      return params_.StartObject();
    }
    if (!opened_) {
      opened_ = true;  // the request itself
      return true;
    }
    return start_params() && params_.StartObject();
  }
  bool StartArray() {
    if (in_params()) {
      ++params_depth_;
      return params_.StartArray();
    }
    return start_params() && params_.StartArray();  // at the top: a batch, the general path's
  }
  bool Key(const Ch* text, SizeType length, bool copy) {
    if (in_params()) return params_.Key(text, length, copy);
    const std::string_view name(text, length);
    member_ = name == "jsonrpc" ? Member::jsonrpc
              : name == "method" ? Member::method
              : name == "id"     ? Member::id
              : name == "params" ? Member::params
                                 : Member::other;
    if (member_ == Member::other) return false;
    auto& seen = seen_[static_cast<std::size_t>(member_)];
    if (seen) return false;  // a repeated member: the general path names it
    seen = true;
    return true;
  }
  bool EndObject(SizeType members) {
    if (in_params()) {
      --params_depth_;
      return params_.EndObject(members);
    }
    closed_ = true;
    return true;
  }
  bool EndArray(SizeType elements) {
    --params_depth_;  // arrays are opened only inside params
    return params_.EndArray(elements);
  }

  /// The whole line was one plain request, now in the Request.
  bool complete() const {
    return closed_ && seen_[static_cast<std::size_t>(Member::jsonrpc)] &&
           seen_[static_cast<std::size_t>(Member::method)] && !params_.found_duplicate();
  }

 private:
  enum class Member : std::size_t { jsonrpc, method, id, params, other };

  bool in_params() const { return params_depth_ > 0; }
  bool start_params() {
    if (member_ != Member::params) return false;
    params_depth_ = 1;
    return true;
  }
  bool id_value(json value) {
    if (member_ != Member::id) return false;
    request_.id = std::move(value);
    return true;
  }

  Request& request_;
  DocumentBuilder params_;
  std::size_t params_depth_ = 0;  ///< open containers inside params
  Member member_ = Member::other;  ///< the envelope member whose value comes next
  std::array<bool, 4> seen_{};
  bool opened_ = false;
  bool closed_ = false;
};

/// A UTF-8 byte order mark is skipped, as json::parse does (RFC 8259 §8.1
/// allows either); returns the bytes skipped.
std::size_t skip_bom(std::string_view& text) {
  if (!text.starts_with("\xEF\xBB\xBF")) return 0;
  text.remove_prefix(3);
  return 3;
}

rapidjson::Reader& thread_reader() {
  thread_local rapidjson::Reader reader;
  return reader;
}

/// `text` copied into a per-thread buffer the reader may write into, ending
/// in the NUL the in-place stream stops at (the caller has refused NUL bytes
/// inside the line). The buffer keeps its capacity, so a line costs a copy,
/// not an allocation.
rapidjson::InsituStringStream insitu_copy(std::string_view text) {
  thread_local std::string buffer;
  constexpr std::size_t kKeptCapacity = 64 * 1024;  // tachyd's line limit
  if (buffer.capacity() > kKeptCapacity && text.size() <= kKeptCapacity) {
    buffer.clear();
    buffer.shrink_to_fit();
  }
  buffer.assign(text);
  return rapidjson::InsituStringStream(buffer.data());
}

std::string_view describe(rapidjson::ParseErrorCode code) {
  switch (code) {
    case rapidjson::kParseErrorDocumentEmpty:
      return "no JSON value";
    case rapidjson::kParseErrorDocumentRootNotSingular:
      return "text after the JSON value";
    case rapidjson::kParseErrorValueInvalid:
      return "invalid value";
    case rapidjson::kParseErrorObjectMissName:
      return "expected a member name in double quotes";
    case rapidjson::kParseErrorObjectMissColon:
      return "expected ':' after a member name";
    case rapidjson::kParseErrorObjectMissCommaOrCurlyBracket:
      return "expected ',' or '}' after an object member";
    case rapidjson::kParseErrorArrayMissCommaOrSquareBracket:
      return "expected ',' or ']' after an array element";
    case rapidjson::kParseErrorStringUnicodeEscapeInvalidHex:
      return "expected four hex digits after \\u";
    case rapidjson::kParseErrorStringUnicodeSurrogateInvalid:
      return "a UTF-16 high surrogate escape not followed by a low one";
    case rapidjson::kParseErrorStringEscapeInvalid:
      return "an invalid escape or an unescaped control character in a string";
    case rapidjson::kParseErrorStringMissQuotationMark:
      return "a string without its closing quote";
    case rapidjson::kParseErrorStringInvalidEncoding:
      return "invalid UTF-8 in a string";
    case rapidjson::kParseErrorNumberTooBig:
      return "number overflow";
    case rapidjson::kParseErrorNumberMissFraction:
      return "expected digits after the decimal point";
    case rapidjson::kParseErrorNumberMissExponent:
      return "expected digits in the exponent";
    default:
      return "syntax error";
  }
}

/// The number literal that starts at `offset`, for an overflow message.
std::string_view literal_at(std::string_view text, std::size_t offset) {
  constexpr std::size_t kMaxLiteralBytes = 40;
  std::size_t end = offset;
  while (end < text.size() && end - offset < kMaxLiteralBytes && text[end] != '\0' &&
         std::strchr("+-.0123456789eE", text[end]) != nullptr) {
    ++end;
  }
  return text.substr(offset, end - offset);
}

}  // namespace

JsonTextResult parse_json_text(std::string_view text, json& document) {
  const std::size_t skipped = skip_bom(text);
  DocumentBuilder builder(document);
  rapidjson::InsituStringStream stream = insitu_copy(text);
  const rapidjson::ParseResult parsed = thread_reader().Parse<kReadFlags>(stream, builder);
  JsonTextResult result;
  if (!parsed.IsError()) {
    result.first_duplicate = std::move(builder.first_duplicate());
    return result;
  }
  const std::size_t byte = parsed.Offset() + skipped + 1;
  if (parsed.Code() == rapidjson::kParseErrorTermination) {
    result.error = fmt::format("{} at byte {}", builder.stop_reason(), byte);
  } else if (parsed.Code() == rapidjson::kParseErrorNumberTooBig) {
    result.error = fmt::format("number overflow parsing '{}' at byte {}", literal_at(text, parsed.Offset()), byte);
  } else if (parsed.Offset() >= text.size() && parsed.Code() != rapidjson::kParseErrorDocumentEmpty) {
    // A truncated line (a client that split a request over two lines).
    result.error = fmt::format("the line ends inside the JSON value: {} at byte {}", describe(parsed.Code()), byte);
  } else {
    result.error = fmt::format("{} at byte {}", describe(parsed.Code()), byte);
  }
  return result;
}

std::optional<Request> read_plain_request(std::string_view text) {
  skip_bom(text);
  std::optional<Request> request{std::in_place};
  RequestReader reader(*request);
  rapidjson::InsituStringStream stream = insitu_copy(text);
  const rapidjson::ParseResult parsed = thread_reader().Parse<kReadFlags>(stream, reader);
  if (parsed.IsError() || !reader.complete()) return std::nullopt;
  return request;
}

}  // namespace tachy::protocol::detail
