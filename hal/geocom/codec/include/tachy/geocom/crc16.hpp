// SPDX-License-Identifier: Apache-2.0
// CRC-16/ARC (reflected polynomial 0xA001, init 0, no final xor): the checksum
// of GeoCOM's optional checksum variant (geocom.md "Framing"; Leica does not
// document the algorithm, it was established by testing instruments).
#pragma once

#include <cstdint>
#include <string_view>

namespace tachy::geocom {

/// CRC-16/ARC of the bytes; crc16_arc("123456789") == 0xBB3D (the standard check value).
std::uint16_t crc16_arc(std::string_view bytes);

}  // namespace tachy::geocom
