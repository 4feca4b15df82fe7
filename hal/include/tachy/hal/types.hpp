// SPDX-License-Identifier: Apache-2.0
// The values that cross the instrument boundary. Angles in radians (Hz
// clockwise from the instrument's zero, V zenith angle, face I unless stated),
// distances in metres, times on the HAL's clock.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tachy/hal/clock.hpp"
#include "tachy/hal/error.hpp"

namespace tachy::hal {

/// EDM measuring programs. The instrument maps them to its own mode numbers.
enum class EdmMode {
  standard,  ///< one precise reflectorless shot
  fast,      ///< a quicker, less precise shot
  tracking,  ///< continuous shots, the latest returned
  average,   ///< several shots averaged
};

std::string_view to_string(EdmMode mode);
std::optional<EdmMode> edm_mode_from_string(std::string_view name);

/// Quality flags on a reading: warnings that leave the data valid.
namespace quality {
inline constexpr std::uint32_t kNone = 0;
/// The instrument could not apply all corrections (compensator out of range…;
/// GeoCOM 1283; its angle-only variant 1288 carries no distance).
inline constexpr std::uint32_t kNoFullCorrection = 1u << 0;
/// The accuracy is not guaranteed (GeoCOM 1284; 1289 carries no distance).
inline constexpr std::uint32_t kAccuracyNotGuaranteed = 1u << 1;
/// The EDM return was weak: the distance is valid but noisier than specified.
inline constexpr std::uint32_t kWeakSignal = 1u << 2;
}  // namespace quality

/// Names of the set flags, e.g. {"no_full_correction"}, for the protocol.
std::vector<std::string> quality_flag_names(std::uint32_t flags);

struct Angles {
  double hz_rad = 0.0;
  double v_rad = 0.0;
  Clock::duration time{};  ///< when the reading was taken, HAL clock
};

struct Measurement {
  double hz_rad = 0.0;
  double v_rad = 0.0;
  double distance_m = 0.0;  ///< slope distance along the EDM beam
  EdmMode mode = EdmMode::standard;
  Clock::duration time{};   ///< when the reading was taken, HAL clock
  /// How long the shot took on the instrument (instrument time, not compute).
  std::chrono::duration<double> instrument_duration{0.0};
  std::uint32_t flags = quality::kNone;
  std::optional<InstrumentCode> instrument_code;  ///< e.g. a GeoCOM warning code
};

/// Outcome of a positioning: where the axes ended and how long it took.
struct MoveResult {
  Angles reached;
  std::chrono::duration<double> instrument_duration{0.0};
};

struct Capabilities {
  bool motorized = false;
  bool reflectorless = false;
  bool camera = false;
  bool laser_pointer = false;
};

/// Pinhole intrinsics of the telescope camera in pixels (thesis eqn. 3.29).
struct CameraIntrinsics {
  double fx_px = 0.0;
  double fy_px = 0.0;
  double cx_px = 0.0;
  double cy_px = 0.0;
  int width_px = 0;
  int height_px = 0;
};

struct InstrumentInfo {
  std::string model;
  std::string serial;
  std::string firmware;
  Capabilities capabilities;
  std::optional<CameraIntrinsics> camera;  ///< present when capabilities.camera
  bool simulated = false;
};

/// An 8-bit greyscale image, row-major, width·height bytes.
struct CameraImage {
  int width_px = 0;
  int height_px = 0;
  std::vector<std::uint8_t> pixels;
  CameraIntrinsics intrinsics;
  Angles pointing;  ///< the axes' reading when the image was taken
};

}  // namespace tachy::hal
