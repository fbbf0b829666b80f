// test_memory_budget.cpp — byte sizes users type (--max-memory) and read, and
// the budget large allocations are checked against.
#include "vdbvox/base/error.h"
#include "vdbvox/base/memory_budget.h"

#include <gtest/gtest.h>

#include <string>

using namespace vdbvox;

TEST(MemoryBudget, ParsesUnitsInAnyCase)
{
    EXPECT_EQ(parseByteSize("1000000"), 1000000u);
    EXPECT_EQ(parseByteSize("512B"), 512u);
    EXPECT_EQ(parseByteSize("4k"), 4096u);
    EXPECT_EQ(parseByteSize("4KB"), 4096u);
    EXPECT_EQ(parseByteSize("4KiB"), 4096u);
    EXPECT_EQ(parseByteSize("512M"), uint64_t(512) << 20);
    EXPECT_EQ(parseByteSize("8G"), uint64_t(8) << 30);
    EXPECT_EQ(parseByteSize("1.5GiB"), uint64_t(3) << 29);
    EXPECT_EQ(parseByteSize("2t"), uint64_t(2) << 40);
}

TEST(MemoryBudget, RefusesWhatIsNoSize)
{
    for (const std::string bad : {"", "G", "abc", "-1G", "0", "0M", "12X", "5 GB", "nan", "inf", "1e30"})
        EXPECT_THROW(parseByteSize(bad), UsageError) << "'" << bad << "'";
    try {
        parseByteSize("12X");
        FAIL() << "12X parsed";
    } catch (const UsageError& e) {
        EXPECT_NE(std::string(e.what()).find("unknown size unit 'X'"), std::string::npos) << e.what();
    }
}

TEST(MemoryBudget, FormatsInBinaryUnits)
{
    EXPECT_EQ(formatBytes(0), "0 B");
    EXPECT_EQ(formatBytes(1023), "1023 B");
    EXPECT_EQ(formatBytes(1536), "1.50 KiB");
    EXPECT_EQ(formatBytes(uint64_t(12) << 20), "12.0 MiB");
    EXPECT_EQ(formatBytes(uint64_t(3) << 29), "1.50 GiB");
}

TEST(MemoryBudget, RequireRefusesAboveTheLimitWithTheFigures)
{
    const MemoryBudget budget{uint64_t(1) << 30};
    EXPECT_NO_THROW(budget.require(uint64_t(1) << 30, "a grid"));
    try {
        budget.require((uint64_t(3) << 29) + 1, "a 1024^3 grid");
        FAIL() << "not refused";
    } catch (const Error& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("a 1024^3 grid would need 1.50 GiB"), std::string::npos) << m;
        EXPECT_NE(m.find("memory limit of 1.00 GiB"), std::string::npos) << m;
        EXPECT_NE(m.find("--max-memory"), std::string::npos) << m;
    }
    EXPECT_NO_THROW(MemoryBudget{0}.require(~uint64_t(0), "anything")); // 0: no limit
}

TEST(MemoryBudget, TheProcessBudgetIsSetOnce)
{
    const MemoryBudget before = MemoryBudget::process();
    EXPECT_GT(before.limitBytes, 0u);
    MemoryBudget::setProcess(MemoryBudget{12345});
    EXPECT_EQ(MemoryBudget::process().limitBytes, 12345u);
    MemoryBudget::setProcess(before);
    EXPECT_EQ(MemoryBudget::process().limitBytes, before.limitBytes);
}
