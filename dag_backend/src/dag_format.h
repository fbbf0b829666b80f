// dag_format.h — the .svdag file: a checksummed header around the DAG
// buffer, and the validation that makes loading a hostile file safe.
//
// Runs on: host.  Byte layout: docs/FORMATS.md, section ".svdag".
#pragma once

#include "dag_build.h"

#include "vdbvox/base/coord.h"
#include "vdbvox/base/transform.h"

#include <cstdint>
#include <memory>
#include <string>

namespace vdbvox {
class NormalField;
}

namespace vdbvox::dag {

/// 2: compact geometry (bit-packed nodes, class-coded references); version
/// 1 (word-aligned nodes, 32-bit references) was written only by the
/// development builds of 2026-12-17 and is refused with a note to convert
/// again.
constexpr uint32_t kFileVersion = 2;
constexpr size_t kFileHeaderBytes = 104;

/// Writes the buffer atomically (temp file + rename), with the stored
/// normals' section when `normals` is given.
void writeFile(const std::string& path, const Buffer& buffer, const Transform& xform, const CoordBBox& extent,
               const NormalField* normals = nullptr);

/// Reads and validates a file; throws vdbvox::Error naming the file and byte.
Buffer readFile(const std::string& path, Transform& xform, CoordBBox& extent,
                std::shared_ptr<const NormalField>* normals = nullptr);
bool hasMagic(const std::string& path);

/// Checks every count, offset, mask, child reference and colour index of a
/// buffer against its size and the layout's invariants, so that no walk over
/// an accepted buffer reads outside it.  Returns "" when valid, else a
/// sentence naming the byte at fault (buffer offset + fileOffset).
std::string validateBuffer(const uint8_t* data, size_t size, size_t fileOffset = 0);

} // namespace vdbvox::dag
