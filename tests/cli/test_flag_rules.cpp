// test_flag_rules.cpp — the flag table itself (tools/flag_rules.h): a flag
// without a rule stops the tool, a given flag outside its facets or its range
// is a usage error naming it, and an ungiven one is never judged.
#include "flag_rules.h"

#include "vdbvox/base/error.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <list>
#include <stdexcept>
#include <string>
#include <vector>

using namespace vdbvox::cli;

namespace {

/// An app with one subcommand "cmd" carrying --res (mesh input, 1..64) and
/// --shout (always).  The rule tables are keyed by the subcommand, for the
/// tool's lifetime: fixtures() keeps every one alive, so no two share an address.
struct Fixture {
    CLI::App app;
    CLI::App* cmd = nullptr;
    int res = 0;
    bool shout = false;
    explicit Fixture(bool withRules)
    {
        cmd = app.add_subcommand("cmd");
        cmd->add_option("--res", res);
        cmd->add_flag("--shout", shout);
        if (withRules) {
            flagRules(*cmd).when("--res", kMeshInput, "mesh input").range(1, 64);
            flagRules(*cmd).always("--shout");
        }
    }
    /// Parses `args` (after the subcommand name).
    void parse(std::vector<std::string> args)
    {
        args.insert(args.begin(), "cmd");
        std::reverse(args.begin(), args.end()); // CLI11 takes them last first
        app.parse(args);
    }
};

Fixture& makeFixture(bool withRules = true)
{
    static std::list<Fixture> fixtures;
    return fixtures.emplace_back(withRules);
}

std::string usageErrorOf(const CLI::App& cmd, uint32_t facets)
{
    try {
        checkFlags(cmd, facets, "this run");
    } catch (const vdbvox::UsageError& e) {
        return e.what();
    }
    return "";
}

} // namespace

TEST(FlagRules, AnOptionWithoutARuleStopsTheTool)
{
    Fixture& f = makeFixture(false);
    flagRules(*f.cmd).always("--shout");
    try {
        verifyFlagRules(f.app);
        FAIL() << "--res has no rule";
    } catch (const std::logic_error& e) {
        EXPECT_NE(std::string(e.what()).find("cmd --res"), std::string::npos) << e.what();
    }
    flagRules(*f.cmd).always("--res");
    EXPECT_NO_THROW(verifyFlagRules(f.app));
}

TEST(FlagRules, AGivenFlagOutsideItsFacetsIsRefused)
{
    Fixture& f = makeFixture();
    f.parse({"--res", "8"});
    EXPECT_EQ(usageErrorOf(*f.cmd, kVoxelInput), "--res applies to mesh input, not to this run: drop it");
    EXPECT_EQ(usageErrorOf(*f.cmd, kMeshInput), "");
    EXPECT_EQ(usageErrorOf(*f.cmd, kMeshInput | kVoxelInput), "") << "any one facet is enough";
}

TEST(FlagRules, FlagsNotGivenAreNeverJudged)
{
    Fixture& f = makeFixture();
    f.parse({"--shout"});
    EXPECT_EQ(usageErrorOf(*f.cmd, kVoxelInput), "") << "--res was not given";
}

TEST(FlagRules, ValuesOutsideTheRangeAreRefused)
{
    for (const auto& [value, ok] : std::vector<std::pair<std::string, bool>>{
             {"0", false}, {"1", true}, {"64", true}, {"65", false}, {"-3", false}}) {
        Fixture& f = makeFixture();
        f.parse({"--res", value});
        const std::string e = usageErrorOf(*f.cmd, kMeshInput);
        if (ok) EXPECT_EQ(e, "") << value;
        else EXPECT_EQ(e, "--res must be 1..64, got " + value);
    }
}

TEST(FlagRules, RenderFacetsFollowTheMode)
{
    EXPECT_TRUE(renderFacets("first", false, false) & kLitRender);
    EXPECT_TRUE(renderFacets("first", false, false) & kAimedCamera);
    EXPECT_FALSE(renderFacets("first", false, true) & kAimedCamera);
    EXPECT_FALSE(renderFacets("accumulate", false, false) & kLitRender);
    EXPECT_TRUE(renderFacets("accumulate", true, false) & kLitRender);
    EXPECT_FALSE(renderFacets("mip", true, false) & (kLitRender | kFirstHit | kAccumulate));
    EXPECT_THROW(renderFacets("sketch", false, false), vdbvox::UsageError);
}
