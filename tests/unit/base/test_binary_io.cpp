// test_binary_io.cpp — checksums, bounds-checked reads and atomic writes.
#include "test_util.h"

#include "vdbvox/base/binary_io.h"
#include "vdbvox/base/error.h"

#include <fstream>
#include <vector>

using namespace vdbvox;

TEST(Checksum, DetectsFlipsReorderingAndLength)
{
    std::vector<uint8_t> a(1000);
    for (size_t i = 0; i < a.size(); ++i) a[i] = uint8_t(i * 7 + 3);
    const uint64_t base = checksum64(a.data(), a.size());
    auto b = a;
    b[517] ^= 0x10;
    EXPECT_NE(checksum64(b.data(), b.size()), base);
    b = a;
    std::swap(b[0], b[8]); // swap two whole words' first bytes
    EXPECT_NE(checksum64(b.data(), b.size()), base);
    EXPECT_NE(checksum64(a.data(), a.size() - 1), base);
    EXPECT_EQ(checksum64(a.data(), a.size()), base);
}

TEST(BinaryReader, RefusesToReadPastTheEndWithOffset)
{
    test::TempDir dir;
    const std::string path = dir.file("short.bin");
    std::ofstream(path, std::ios::binary) << "abcdef";
    BinaryReader in(path);
    char buf[4];
    in.read(buf, 4, "the first word");
    try {
        in.read(buf, 4, "the second word");
        FAIL() << "read past the end";
    } catch (const Error& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("short.bin"), std::string::npos) << msg;
        EXPECT_NE(msg.find("byte 4"), std::string::npos) << msg;
        EXPECT_NE(msg.find("the second word"), std::string::npos) << msg;
    }
}

TEST(BinaryReader, MissingFileNamesIt)
{
    try {
        BinaryReader in("/nonexistent/file.vxd");
        FAIL();
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("/nonexistent/file.vxd: no such file"), std::string::npos);
    }
}

TEST(AtomicFileWriter, OldFileSurvivesAFailedWrite)
{
    test::TempDir dir;
    const std::string path = dir.file("out.bin");
    std::ofstream(path, std::ios::binary) << "old";
    {
        AtomicFileWriter w(path);
        w.write("new data", 8);
        // Destroyed without commit: as if the run failed half way.
    }
    std::ifstream in(path);
    std::string content;
    in >> content;
    EXPECT_EQ(content, "old");
    EXPECT_EQ(dir.entryCount(), 1u) << "the temporary file must be removed";
}

TEST(AtomicFileWriter, CommitReplaces)
{
    test::TempDir dir;
    const std::string path = dir.file("out.bin");
    std::ofstream(path, std::ios::binary) << "old";
    AtomicFileWriter w(path);
    w.write("new", 3);
    w.commit();
    std::ifstream in(path);
    std::string content;
    in >> content;
    EXPECT_EQ(content, "new");
    EXPECT_EQ(dir.entryCount(), 1u);
}

TEST(AtomicFileWriter, MissingFolderIsAClearError)
{
    try {
        AtomicFileWriter w("/nonexistent-folder/out.bin");
        FAIL();
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("does not exist"), std::string::npos) << e.what();
    }
}
