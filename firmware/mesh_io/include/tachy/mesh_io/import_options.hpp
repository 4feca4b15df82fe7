// SPDX-License-Identifier: Apache-2.0
// How a mesh file's coordinates map into tachy's frame (metres, z up).
#pragma once

#include <optional>
#include <string_view>

#include "tachy/geometry/triangle_mesh.hpp"

namespace tachy::mesh_io {

/// The file's up axis. CAD tools and game engines disagree (Z-up vs Y-up).
enum class UpAxis { z, y };

std::optional<UpAxis> up_axis_from_string(std::string_view name);
std::string_view to_string(UpAxis axis);

struct ImportOptions {
  double unit_scale = 1.0;  ///< metres per file unit: 0.001 for millimetre files
  UpAxis up_axis = UpAxis::z;
};

/// Scales to metres and rotates a Y-up file to Z-up (x stays, y_file → z,
/// z_file → −y), keeping handedness and triangle winding.
void apply_import_options(geometry::TriangleMesh& mesh, const ImportOptions& options);

}  // namespace tachy::mesh_io
