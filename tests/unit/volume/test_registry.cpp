// test_registry.cpp — backends by name, extension and content.
#include "test_util.h"

#include "vdbvox/volume/dense_volume.h"
#include "vdbvox/base/error.h"
#include "vdbvox/volume/registry.h"

#include <fstream>

using namespace vdbvox;

TEST(Registry, FindsDenseByNameExtensionAndContent)
{
    const BackendRegistry& reg = BackendRegistry::global();
    ASSERT_NE(reg.byName("dense"), nullptr);
    EXPECT_EQ(reg.byExtension("x/y/scene.VXD"), reg.byName("dense"));
    EXPECT_EQ(reg.byExtension("scene.unknown"), nullptr);

    test::TempDir dir;
    // Content wins over the extension: a .vxd written under another name still opens.
    const std::string path = dir.file("renamed.bin");
    DenseVolume v(CoordBBox::fromDim(4, 4, 4), Transform());
    v.setVoxel(Coord(1, 2, 3), Rgba8(1, 2, 3, 4));
    v.save(path);
    EXPECT_EQ(reg.forFile(path), reg.byName("dense"));
    const auto loaded = reg.open(path);
    EXPECT_STREQ(loaded->backendName(), "dense");
    EXPECT_EQ(loaded->getVoxel(Coord(1, 2, 3)), Rgba8(1, 2, 3, 4));
}

TEST(Registry, UnknownBackendListsTheKnownOnes)
{
    try {
        BackendRegistry::global().require("sparse-magic");
        FAIL();
    } catch (const UsageError& e) {
        EXPECT_NE(std::string(e.what()).find("dense"), std::string::npos) << e.what();
    }
}

TEST(Registry, OpeningAForeignFileSaysWhichFormatsAreKnown)
{
    test::TempDir dir;
    const std::string path = dir.file("notes.txt");
    std::ofstream(path) << "hello";
    try {
        BackendRegistry::global().open(path);
        FAIL();
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find(".vxd"), std::string::npos) << e.what();
    }
    EXPECT_THROW(BackendRegistry::global().open(dir.file("missing.vxd")), Error);
}
