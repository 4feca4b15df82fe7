// SPDX-License-Identifier: Apache-2.0
#include "tachy/protocol/line_framer.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

using namespace tachy::protocol;

namespace {

std::vector<FramerEvent> lines(std::initializer_list<const char*> texts) {
  std::vector<FramerEvent> events;
  for (const char* text : texts) events.emplace_back(std::string{text});
  return events;
}

/// Feeds `stream` in pieces whose lengths are drawn from `rng` (1…max_piece).
std::vector<FramerEvent> feed_split(LineFramer& framer, std::string_view stream, std::mt19937_64& rng,
                                    std::size_t max_piece) {
  std::uniform_int_distribution<std::size_t> piece(1, max_piece);
  std::vector<FramerEvent> events;
  while (!stream.empty()) {
    const std::size_t n = std::min(piece(rng), stream.size());
    framer.feed(stream.substr(0, n), events);
    stream.remove_prefix(n);
    // The bound of line_framer.hpp holds after every chunk, whatever arrives.
    REQUIRE(framer.buffered_bytes() <= framer.max_line_bytes() + 1);
  }
  return events;
}

/// Independent oracle: split the whole stream at "\n", then apply the rules
/// of line_framer.hpp to each complete line.
std::vector<FramerEvent> reference_split(std::string_view stream, std::size_t max_line_bytes) {
  std::vector<FramerEvent> events;
  std::size_t start = 0;
  for (std::size_t nl = stream.find('\n'); nl != std::string_view::npos; nl = stream.find('\n', start)) {
    std::string line{stream.substr(start, nl - start)};
    start = nl + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.size() > max_line_bytes) {
      events.emplace_back(LineTooLong{line.size()});
    } else if (line.find_first_not_of(" \t\r") != std::string::npos) {
      events.emplace_back(std::move(line));
    }
  }
  return events;
}

/// A stream mixing short JSON-ish lines, binary bytes (NUL included), blank
/// lines, CRLF and LF endings, lone CRs and over-long lines.
std::string random_stream(std::mt19937_64& rng, std::size_t line_count, std::size_t max_line_bytes) {
  std::uniform_int_distribution<int> kind(0, 9);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<std::size_t> short_length(0, max_line_bytes);
  std::uniform_int_distribution<std::size_t> long_length(max_line_bytes + 1, 4 * max_line_bytes);
  std::string stream;
  for (std::size_t i = 0; i < line_count; ++i) {
    const int k = kind(rng);
    std::size_t length = k == 0 ? long_length(rng) : short_length(rng);
    if (k == 1) length = 0;
    if (k == 2) length = max_line_bytes;  // right at the limit
    std::string line;
    for (std::size_t j = 0; j < length; ++j) {
      char c = static_cast<char>(byte(rng));
      if (c == '\n') c = '\r';  // a lone CR in the middle of a line
      line.push_back(c);
    }
    if (k == 3) line = " \t ";
    stream += line;
    stream += (k % 2 == 0) ? "\r\n" : "\n";
  }
  return stream;
}

}  // namespace

TEST_CASE("complete lines come out without their terminator") {
  LineFramer framer;
  CHECK(framer.feed("{\"a\":1}\n{\"b\":2}\n") == lines({"{\"a\":1}", "{\"b\":2}"}));
  CHECK(framer.buffered_bytes() == 0);
}

TEST_CASE("a line split across chunks is joined") {
  LineFramer framer;
  CHECK(framer.feed("{\"jsonrpc\":").empty());
  CHECK(framer.buffered_bytes() == 11);
  CHECK(framer.feed("\"2.0\"}").empty());
  CHECK(framer.feed("\n{\"x\"") == lines({"{\"jsonrpc\":\"2.0\"}"}));
  CHECK(framer.feed(":1}\n") == lines({"{\"x\":1}"}));
}

TEST_CASE("CRLF is accepted and the CR stripped even when split from its LF") {
  LineFramer framer;
  CHECK(framer.feed("abc\r\ndef\r") == lines({"abc"}));
  CHECK(framer.feed("\n") == lines({"def"}));
  LineFramer second;
  CHECK(second.feed("one\r\ntwo\n") == lines({"one", "two"}));
}

TEST_CASE("a CR that is not before LF stays part of the line") {
  LineFramer framer;
  CHECK(framer.feed("a\rb\n") == lines({"a\rb"}));
  CHECK(framer.feed("c\r\r\n") == lines({"c\r"}));
}

TEST_CASE("empty and blank lines are skipped") {
  LineFramer framer;
  CHECK(framer.feed("\n\r\n  \t\n\r\r\nx\n\n") == lines({"x"}));
}

TEST_CASE("binary garbage and NUL bytes pass through intact") {
  LineFramer framer;
  const std::string garbage{"\x00\xff\xfe{\x00]\x80", 7};
  const auto events = framer.feed(garbage + "\n");
  REQUIRE(events.size() == 1);
  CHECK(std::get<std::string>(events[0]) == garbage);
  CHECK(std::get<std::string>(events[0]).size() == 7);
}

TEST_CASE("a line of exactly the limit is accepted with LF or CRLF") {
  LineFramer framer{8};
  CHECK(framer.feed("12345678\n") == lines({"12345678"}));
  CHECK(framer.feed("12345678\r").empty());
  CHECK(framer.buffered_bytes() == 9);  // the +1 of the bound: a CR awaiting its LF
  CHECK(framer.feed("\n") == lines({"12345678"}));
}

TEST_CASE("one byte over the limit yields one line-too-long event and recovery") {
  LineFramer framer{8};
  auto events = framer.feed("123456789\n{\"ok\":1}\n");
  REQUIRE(events.size() == 2);
  CHECK(events[0] == FramerEvent{LineTooLong{9}});
  CHECK(events[1] == FramerEvent{std::string{"{\"ok\":1}"}});
  CHECK_FALSE(framer.discarding());
}

TEST_CASE("a CR after a full line followed by more content makes the line too long") {
  LineFramer framer{8};
  CHECK(framer.feed("12345678\r").empty());
  CHECK(framer.feed("x").empty());
  CHECK(framer.discarding());
  CHECK(framer.buffered_bytes() == 0);
  // Content is "12345678\rx" (10 bytes); the final CR before LF is the terminator's.
  CHECK(framer.feed("\r\nnext\n") == std::vector<FramerEvent>{LineTooLong{10}, std::string{"next"}});
}

TEST_CASE("an over-long line reports its full length only once it ends") {
  LineFramer framer{16};
  const std::string chunk(1000, 'x');
  std::vector<FramerEvent> events;
  for (int i = 0; i < 50; ++i) {
    framer.feed(chunk, events);
    CHECK(framer.buffered_bytes() == 0);
  }
  CHECK(events.empty());
  CHECK(framer.discarding());
  framer.feed("tail\r\n{}\n", events);
  CHECK(events == std::vector<FramerEvent>{LineTooLong{50004}, std::string{"{}"}});
}

TEST_CASE("memory stays bounded by the default limit under a 10 MB line") {
  LineFramer framer;
  CHECK(framer.max_line_bytes() == 65536);
  const std::string chunk(4096, '[');
  std::vector<FramerEvent> events;
  for (int i = 0; i < 2560; ++i) {
    framer.feed(chunk, events);
    REQUIRE(framer.buffered_bytes() <= 65537);
  }
  framer.feed("\n", events);
  CHECK(events == std::vector<FramerEvent>{LineTooLong{std::uint64_t{2560} * 4096}});
}

TEST_CASE("finish returns an unterminated last line or its too-long report") {
  LineFramer framer{8};
  CHECK(framer.finish() == std::nullopt);
  CHECK(framer.feed("abc").empty());
  CHECK(framer.finish() == FramerEvent{std::string{"abc"}});
  CHECK(framer.buffered_bytes() == 0);
  CHECK(framer.feed("   ").empty());
  CHECK(framer.finish() == std::nullopt);
  CHECK(framer.feed("0123456789").empty());
  CHECK(framer.finish() == FramerEvent{LineTooLong{10}});
  CHECK_FALSE(framer.discarding());
  CHECK(framer.feed("ok\n") == lines({"ok"}));
}

TEST_CASE("a zero limit is refused") { CHECK_THROWS_AS(LineFramer{0}, std::invalid_argument); }

TEST_CASE("random chunk splits of a stream give the same events as whole-stream splitting") {
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    std::mt19937_64 rng{seed};
    const std::size_t max_line_bytes = 1 + seed % 23;
    const std::string stream = random_stream(rng, 60, max_line_bytes);
    const auto expected = reference_split(stream, max_line_bytes);

    LineFramer whole{max_line_bytes};
    CHECK(whole.feed(stream) == expected);

    LineFramer bytewise{max_line_bytes};
    CHECK(feed_split(bytewise, stream, rng, 1) == expected);

    LineFramer random{max_line_bytes};
    CHECK(feed_split(random, stream, rng, 3 * max_line_bytes) == expected);
    CHECK(random.buffered_bytes() == 0);
    CHECK_FALSE(random.discarding());
  }
}
