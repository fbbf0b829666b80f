// mesh/mesh_io.h — triangle meshes from and to files.
//
// Runs on: host.  Thread-compatible (no shared state).
// Readers: OBJ (+MTL diffuse colours and map_Kd textures, negative indices,
// polygons fanned into triangles, line continuations), PLY (ascii and
// binary, either byte order; face lists named vertex_indices or
// vertex_index; vertex colours and nx/ny/nz normals), OFF, STL (ascii and
// binary), and point clouds as text (.xyz, .pts).  A file with vertices and
// no faces is a point cloud (Mesh::isPointCloud).  They are
// ours rather than CGAL's because every error must name the file and the
// line or byte offset (docs/ARCHITECTURE.md).  Writers: OBJ and PLY with
// per-vertex colours, atomic (temporary file + rename).
#pragma once

#include "vdbvox/mesh/mesh.h"

#include <string>

namespace vdbvox {

/// Reads a mesh or point cloud by extension (.obj .ply .off .stl .xyz .pts, case-insensitive).
/// Throws vdbvox::Error naming the file and the line or byte at fault.
Mesh loadMesh(const std::string& path);
/// True when `path` has a mesh extension.
bool isMeshFile(const std::string& path);

/// Writes OBJ ("v x y z r g b", colours 0..1, read by MeshLab and Blender) or
/// PLY (binary little-endian, uchar vertex colours) by extension; atomic.
void writeMesh(const Mesh& mesh, const std::string& path);
/// True for the extensions writeMesh accepts (.obj .ply).
bool isWritableMeshFile(const std::string& path);

} // namespace vdbvox
