// SPDX-License-Identifier: Apache-2.0
#include "tachy/geocom/crc16.hpp"

namespace tachy::geocom {

std::uint16_t crc16_arc(std::string_view bytes) {
  // Bitwise, LSB first: a line is at most 1 KiB, a table would buy nothing.
  std::uint16_t crc = 0;
  for (const char c : bytes) {
    crc = static_cast<std::uint16_t>(crc ^ static_cast<std::uint8_t>(c));
    for (int bit = 0; bit < 8; ++bit) {
      const bool lsb = (crc & 1u) != 0;
      crc = static_cast<std::uint16_t>(crc >> 1);
      if (lsb) crc = static_cast<std::uint16_t>(crc ^ 0xA001u);
    }
  }
  return crc;
}

}  // namespace tachy::geocom
