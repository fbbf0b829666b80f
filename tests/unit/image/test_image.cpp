// test_image.cpp — image files through OpenImageIO: formats by extension,
// sRGB encoding of 8-bit formats, linear floats in EXR.
#include "test_util.h"

#include "vdbvox/base/error.h"
#include "vdbvox/image/image.h"

using namespace vdbvox;

namespace {
Image gradient()
{
    Image img(16, 8);
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 16; ++x) img.at(x, y) = Vec4(x / 15.0f, y / 7.0f, 0.5f, 1.0f);
    return img;
}
} // namespace

TEST(Image, SrgbTransferRoundTrips)
{
    for (float v : {0.0f, 0.001f, 0.0031308f, 0.2f, 0.5f, 1.0f}) EXPECT_NEAR(srgbToLinear(linearToSrgb(v)), v, 1e-5f);
    EXPECT_NEAR(linearToSrgb(0.5f), 0.7354f, 1e-3f); // the familiar mid-grey
}

TEST(Image, PngIsSrgbEncodedAndReadsBackLinear)
{
    test::TempDir dir;
    const Image img = gradient();
    img.write(dir.file("g.png"));
    const Image back = Image::read(dir.file("g.png"));
    ASSERT_EQ(back.width(), 16);
    ASSERT_EQ(back.height(), 8);
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 16; ++x) {
            // 8-bit sRGB quantisation error, measured in linear space, is below 1%.
            EXPECT_NEAR(back.at(x, y).x, img.at(x, y).x, 0.01f);
            EXPECT_NEAR(back.at(x, y).y, img.at(x, y).y, 0.01f);
            EXPECT_NEAR(back.at(x, y).w, 1.0f, 1e-6f);
        }
}

TEST(Image, ExrKeepsLinearFloats)
{
    test::TempDir dir;
    Image img(4, 4, Vec4(0.123456f, 2.5f, 0.0f, 0.75f)); // > 1 survives in a float format
    img.write(dir.file("f.exr"));
    const Image back = Image::read(dir.file("f.exr"));
    EXPECT_NEAR(back.at(2, 2).x, 0.123456f, 1e-6f);
    EXPECT_NEAR(back.at(2, 2).y, 2.5f, 1e-6f);
    EXPECT_NEAR(back.at(2, 2).w, 0.75f, 1e-6f);
}

TEST(Image, TiffAndJpegWrite)
{
    test::TempDir dir;
    gradient().write(dir.file("g.tif"));
    gradient().write(dir.file("g.jpg"));
    EXPECT_EQ(Image::read(dir.file("g.tif")).width(), 16);
    EXPECT_EQ(Image::read(dir.file("g.jpg")).height(), 8);
    EXPECT_EQ(dir.entryCount(), 2u);
}

TEST(Image, UnknownExtensionOrFolderIsAClearError)
{
    test::TempDir dir;
    EXPECT_THROW(gradient().write(dir.file("noext")), Error);
    EXPECT_THROW(gradient().write(dir.file("g.notaformat")), Error);
    EXPECT_THROW(gradient().write(dir.file("missing/g.png")), Error);
    EXPECT_EQ(dir.entryCount(), 0u);
}
