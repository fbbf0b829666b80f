// octree_format.h — the .mxo file: a checksummed header around the octree
// buffer, and the validation that makes loading a hostile file safe.
//
// Runs on: host.  Byte layout: docs/FORMATS.md, section ".mxo".
#pragma once

#include "octree_builder.h"

#include "vdbvox/base/coord.h"
#include "vdbvox/base/mapped_file.h"
#include "vdbvox/base/transform.h"

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace vdbvox {
class NormalField;
}

namespace vdbvox::octree {

/// Version 2 adds the volume's extent (the box the user asked for, which the
/// power-of-two cube only covers); version 1 files read with the cube as it.
/// Version 3 is version 2 followed by the stored normals' section
/// (volume/normal_field.h); a volume without normals is still written as
/// version 2, which older builds read.
constexpr uint32_t kFileVersion = 3;
constexpr size_t kFileHeaderBytes = 104;
constexpr size_t kFileHeaderBytesV1 = 80;

/// Writes the buffer atomically (temp file + rename).
/// `beforeCommit` (optional) runs after every byte is written and before
/// the file replaces `path`; throwing there leaves `path` untouched.
void writeFile(const std::string& path, OctreeWords buffer, const Transform& xform, const CoordBBox& extent,
               const NormalField* normals = nullptr, const std::function<void()>& beforeCommit = {});

/// A validated tree inside an opened file: `words` points into `file`.
struct LoadedTree {
    std::shared_ptr<const MappedFile> file;
    OctreeWords words;
};
/// Validates an opened file (mapped or read) in place; throws vdbvox::Error
/// naming the byte.  `extent`: the file's (version 1: the octree's cube).
/// `normals`: the file's stored normals (null when it has none).
LoadedTree readFile(std::shared_ptr<const MappedFile> file, Transform& xform, CoordBBox& extent,
                    std::shared_ptr<const NormalField>* normals = nullptr);
/// The smallest depth whose cube of 2^depth voxels per axis covers `extent`
/// (at least 1).
int depthCovering(const CoordBBox& extent);
bool hasMagic(const std::string& path);

/// Checks every count, offset, mask and colour of a buffer against its size
/// and the layout's invariants (see views/octree_view.h).  Returns "" when
/// valid, else a sentence with the byte offset at fault (buffer offset +
/// fileOffset, so messages name the byte in the file).
std::string validateBuffer(const uint8_t* data, size_t size, size_t fileOffset = 0);

} // namespace vdbvox::octree
