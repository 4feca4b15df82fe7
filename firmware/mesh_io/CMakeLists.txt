# SPDX-License-Identifier: Apache-2.0
# Mesh file parsers (OBJ, STL, PLY) into geometry::TriangleMesh. Parsing works
# on bytes in memory; reading files is the caller's business.
tachy_library(mesh_io DEPS tachy::geometry)
# tinyobjloader is used header-only (its implementation compiled into this
# library, in double precision), so cross and static builds need no libtinyobjloader.
target_include_directories(tachy_mesh_io SYSTEM PRIVATE ${TACHY_TINYOBJLOADER_INCLUDE_DIR})
target_compile_definitions(tachy_mesh_io PRIVATE TINYOBJLOADER_USE_DOUBLE=1)
