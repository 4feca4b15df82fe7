// SPDX-License-Identifier: Apache-2.0
// GeoCOM ASCII lines, both directions (GeoCOM Reference Manual TPS1200 v1.50
// §2.1 and TPS1100 v1.05 §2; summarised in geocom.md "Framing"):
//
//   request  [LF]%R1Q,<rpc>[,<trid>[,<crc>]]:[<p0>[,<p1>…]]<CR><LF>
//   reply         %R1P,<rc_com>[,<trid>[,<crc>]]:<rc>[,<v0>…]<CR><LF>
//
// The client side encodes requests and decodes replies (hal/geocom's driver);
// the server side decodes requests and encodes replies (the emulator in
// sim_hal). Nothing here does I/O.
//
// Checksum variant: <crc> is CRC-16/ARC in decimal over the line as it would
// read without the ",<crc>" field and without leading LF and trailing CR LF
// (geocom.md: established by testing, undocumented by Leica). It needs a
// transaction id in front of it; encoding with a crc and no trid sends trid 0.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tachy/geocom/decoded.hpp"
#include "tachy/geocom/values.hpp"

namespace tachy::geocom {

/// Longest line either side accepts, terminators included. The manuals give
/// no limit; the longest real reply (TMC_GetFullMeas, 8 doubles at 15
/// decimals) is under 250 bytes, so 1 KiB leaves room for long strings.
inline constexpr std::size_t kMaxLineLength = 1024;
/// Transaction ids run 0…32767 and wrap to 0 (geocom.md "Framing").
inline constexpr int kMaxTransactionId = 32767;

struct EncodeOptions {
  bool leading_lf = false;    ///< prefix LF: clears the instrument's receive buffer after (re)connecting
  bool with_crc = false;      ///< the checksum variant
  int double_digits = kDefaultDoubleDigits;  ///< decimals of doubles, 0…15
};

// ---- client side ----

/// `%R1Q,rpc[,trid[,crc]]:params\r\n`. Throws EncodeError for a negative rpc,
/// a trid outside 0…32767, a bad parameter or a line over kMaxLineLength.
std::string encode_request(int rpc, std::optional<int> trid, const std::vector<Param>& params,
                           const EncodeOptions& options = {});

struct Reply {
  int rc_com = 0;                     ///< link-layer code: 0 = the exchange worked
  std::optional<int> trid;            ///< as the instrument sent it
  std::optional<std::uint16_t> crc;   ///< the checksum field, when present (already verified)
  int rc = 0;                         ///< the called function's return code (GRC)
  std::vector<std::string> values;    ///< raw value tokens after rc, in order

  std::size_t size() const { return values.size(); }
  // Typed access to value i (0 = first value after rc): missing_value when
  // i ≥ size(), else the token's parse result.
  Decoded<std::int64_t> int_at(std::size_t i) const;
  Decoded<bool> bool_at(std::size_t i) const;
  Decoded<double> double_at(std::size_t i) const;
  Decoded<std::uint8_t> byte_at(std::size_t i) const;
  Decoded<std::string> string_at(std::size_t i) const;
};

/// Parses a reply line (terminators and a leading LF optional). A checksum
/// field that does not match is bad_checksum. A reply with a non-zero rc_com
/// and nothing after ':' decodes with rc = rc_com (a failed exchange).
Decoded<Reply> decode_reply(std::string_view line);

/// too_few_values unless the reply carries at least `expected` values. Apply
/// it to every reply whose rc says the data are valid (0 and the warnings);
/// real instruments have sent `%R1P,0,0:0` where values were due.
std::optional<DecodeError> check_value_count(const Reply& reply, std::size_t expected);

/// Reads a reply's values in order, remembering the first failure, so a
/// driver can read a whole reply and check once.
class ValueReader {
 public:
  explicit ValueReader(const Reply& reply) : reply_(reply) {}
  std::int64_t next_int();
  bool next_bool();
  double next_double();
  std::uint8_t next_byte();
  std::string next_string();
  /// The first failure, if any; later reads return zero values.
  const std::optional<DecodeError>& error() const { return error_; }
  bool ok() const { return !error_.has_value(); }

 private:
  template <typename T, typename Parse>
  T next(Parse parse);
  const Reply& reply_;
  std::size_t index_ = 0;
  std::optional<DecodeError> error_;
};

// ---- server side ----

struct Request {
  int rpc = 0;
  std::optional<int> trid;
  std::optional<std::uint16_t> crc;  ///< the checksum field, when present
  bool crc_ok = true;                ///< false when crc is present and does not match
  std::vector<std::string> params;   ///< raw parameter tokens
};

/// Parses a request line (terminators and leading LFs optional). A wrong
/// checksum is not an error here: the request comes back with crc_ok false
/// so that the server can answer with its trid (GRC_COM_SRVR_RX_CHECKSUM_ERR).
Decoded<Request> decode_request(std::string_view line);

/// `%R1P,rc_com,trid[,crc]:rc[,values]\r\n`. Real instruments send trid 0
/// when the request had none, so an empty trid is sent as 0.
std::string encode_reply(int rc_com, std::optional<int> trid, int rc, const std::vector<Param>& values,
                         const EncodeOptions& options = {});

// ---- shared ----

/// Splits a comma list of tokens, keeping commas inside "…" strings. An
/// unterminated string is bad_token. An empty list gives no tokens.
Decoded<std::vector<std::string>> split_tokens(std::string_view list);

/// Strips one leading run of LF and trailing CR/LF.
std::string_view strip_terminators(std::string_view line);

}  // namespace tachy::geocom
