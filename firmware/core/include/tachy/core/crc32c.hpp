// SPDX-License-Identifier: Apache-2.0
// CRC-32C (Castagnoli, reflected polynomial 0x82F63B78, initial value and
// final XOR 0xFFFFFFFF; RFC 3720 appendix B.4), the integrity check of a
// journal line. It detects every error of up to 32 consecutive bits, hence
// every single damaged byte, and any other damage with probability 1 − 2⁻³².
#pragma once

#include <cstdint>
#include <string_view>

namespace tachy::core {

/// CRC-32C of bytes; crc32c("123456789") == 0xE3069283.
std::uint32_t crc32c(std::string_view bytes);

}  // namespace tachy::core
