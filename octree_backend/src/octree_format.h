// octree_format.h — the .mxo file: a checksummed header around the octree
// buffer, and the validation that makes loading a hostile file safe.
//
// Runs on: host.  Byte layout: docs/FORMATS.md, section ".mxo".
#pragma once

#include "vdbvox/base/transform.h"

#include <cstdint>
#include <string>
#include <vector>

namespace vdbvox::octree {

constexpr uint32_t kFileVersion = 1;
constexpr size_t kFileHeaderBytes = 80;

/// Writes the buffer atomically (temp file + rename).
void writeFile(const std::string& path, const std::vector<uint64_t>& buffer, const Transform& xform);
/// Reads and fully validates a file; throws vdbvox::Error naming the byte.
std::vector<uint64_t> readFile(const std::string& path, Transform& xform);
bool hasMagic(const std::string& path);

/// Checks every count, offset, mask and colour of a buffer against its size
/// and the layout's invariants (see views/octree_view.h).  Returns "" when
/// valid, else a sentence with the byte offset at fault (buffer offset +
/// fileOffset, so messages name the byte in the file).
std::string validateBuffer(const uint8_t* data, size_t size, size_t fileOffset = 0);

} // namespace vdbvox::octree
