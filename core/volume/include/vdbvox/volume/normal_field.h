// volume/normal_field.h — the optional per-voxel normals a volume carries
// (--normals stored): who builds them, how they are kept and written.
//
// Runs on: host.  Immutable once built (a volume shares it by shared_ptr, a
// copy of the volume shares the same field); thread-safe to read.  The
// render kernels read it through view() (views/normal_view.h, the layout).
//
// Normals are captured where the information exists — the triangles that
// cover a surface voxel (voxelizer.h), an implicit function's gradient
// (procedural), a level set's SDF gradient (the OpenVDB import) — and only
// for voxels on a surface: a solid interior carries none, so the backends'
// uniform cells still merge there.  A voxel without a normal is shaded with
// the cube face, as before.
//
// A mesh's voxels may also carry contours (views/normal_view.h): the slab
// of the voxel's own triangles along its normal, which first-hit rays test.
//
// Serialised form (writeTo/readFrom, used inside .mxo, .vxd; docs/FORMATS.md):
//   uint64 brick count B, uint64 normal count N, then per brick in key order
//   int32 brick x, y, z (voxel coordinates of its corner / 8), uint64 mask[8],
//   then the brick's popcount(mask) uint16 codes, and, in a field with
//   contours, as many uint16 contours.  The reader checks every
//   count against the bytes it has, so a damaged file is refused with the
//   byte offset, never read out of bounds.
#pragma once

#include "vdbvox/base/binary_io.h"
#include "vdbvox/base/coord.h"
#include "vdbvox/base/math.h"
#include "vdbvox/views/normal_view.h"

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace vdbvox {

/// One voxel's normal as the builders hand it over: the octahedral code.
struct NormalRecord {
    Coord coord;
    uint16_t code = 0;
    uint16_t contour = kNoContour; ///< the voxel's slab (normal_view.h); kNoContour: none
};

class NormalField {
public:
    /// Builds the field from records in any order; a later record for the
    /// same voxel wins.  Empty input gives an empty field (view() disabled).
    static std::shared_ptr<const NormalField> build(std::vector<NormalRecord> records);

    uint64_t count() const { return mView.normalCount; }
    uint64_t brickCount() const { return mView.brickCount; }
    /// Whether any voxel carries a contour narrower than its cube.
    bool hasContours() const { return mView.hasContours(); }
    /// How many voxels do.
    uint64_t contourCount() const { return mContourCount; }
    /// Bytes of the lookup buffer (table, bricks, codes).
    size_t memoryBytes() const { return mBuffer.size(); }
    /// The pointer-free lookup over this field's buffer (valid while it lives).
    const NormalView& view() const { return mView; }

    bool normal(const Coord& c, Vec3& out) const { return mView.normal(c, out); }
    bool code(const Coord& c, uint16_t& out) const { return mView.code(c, out); }

    /// Every stored normal, brick by brick in key order, voxels in mask order.
    void forEach(const std::function<void(const NormalRecord&)>& fn) const;
    /// The records in the order forEach gives them.
    std::vector<NormalRecord> records() const;

    /// The field without the voxels `keep` rejects (edits that erase voxels).
    std::shared_ptr<const NormalField> filtered(const std::function<bool(const Coord&)>& keep) const;
    /// The same normals without their contours.
    std::shared_ptr<const NormalField> withoutContours() const;

    /// The serialised form (header comment) appended to `out`.
    void writeTo(std::vector<uint8_t>& out) const;
    /// Reads the serialised form from `in` (the reader's bounds checks and
    /// `what`, the file name, in its errors); `contours`: the form with them.
    static std::shared_ptr<const NormalField> readFrom(BinaryReader& in, bool contours);

    NormalField(const NormalField&) = delete;
    NormalField& operator=(const NormalField&) = delete;
    /// Retires the field's content stamp (what was derived from it goes).
    ~NormalField();

private:
    NormalField() = default;
    /// The field of bricks given by ascending `keys`, their `masks` (8 words
    /// each) and all `codes` brick by brick in mask order, with `contours`
    /// beside them (empty, or all kNoContour: a field without).
    static std::shared_ptr<const NormalField> fromBricks(const std::vector<uint64_t>& keys,
                                                         const std::vector<uint64_t>& masks,
                                                         const std::vector<uint16_t>& codes,
                                                         const std::vector<uint16_t>& contours);

    std::vector<uint8_t> mBuffer;
    NormalView mView;
    uint64_t mContourCount = 0;
};

/// The normal section our own formats append after their voxel payload
/// (.vxd version 2, .mxo version 3, .svdag): 8 tag bytes "VXNORMAL" (or
/// "VXNORMCT" for a field with contours), uint64 byte count S of the
/// serialised field, uint64 checksum64 of it, the S bytes.
void appendNormalSection(std::vector<uint8_t>& out, const NormalField& field);
/// Reads a normal section that must end exactly at the end of the file
/// (errors name `in`'s file and the byte offset).
std::shared_ptr<const NormalField> readNormalSection(BinaryReader& in);

} // namespace vdbvox
