// flag_rules.cpp — the per-subcommand flag tables and their checks (host).
#include "flag_rules.h"

#include "vdbvox/base/error.h"
#include "vdbvox/render/render_settings.h"

#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>

namespace vdbvox::cli {

FlagRule& FlagRule::range(double lo, double hi)
{
    ranged = true;
    min = lo;
    max = hi;
    return *this;
}

FlagRule& FlagRule::atLeast(double lo, bool exclusive)
{
    ranged = true;
    min = lo;
    minExclusive = exclusive;
    return *this;
}

FlagRule& FlagRule::meaning(const std::string& specialValues)
{
    note = specialValues;
    return *this;
}

FlagRule& FlagRules::always(const std::string& flag)
{
    return when(flag, 0, "");
}

FlagRule& FlagRules::when(const std::string& flag, uint32_t facets, const std::string& where)
{
    if (find(flag)) throw std::logic_error("flag " + flag + " has two rules");
    FlagRule r;
    r.flag = flag;
    r.facets = facets;
    r.where = where;
    mRules.push_back(r);
    return mRules.back();
}

const FlagRule* FlagRules::find(const std::string& flag) const
{
    for (const FlagRule& r : mRules)
        if (r.flag == flag) return &r;
    return nullptr;
}

namespace {

// Keyed by the subcommand: the tables live as long as the tool.
std::map<const CLI::App*, FlagRules>& tables()
{
    static std::map<const CLI::App*, FlagRules> t;
    return t;
}

std::string nameOf(const CLI::Option& opt)
{
    return opt.get_name(false, false);
}

std::string numberText(double v)
{
    if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
    std::ostringstream s;
    s << v;
    return s.str();
}

std::string rangeText(const FlagRule& r)
{
    std::string t;
    if (std::isinf(r.max)) t = (r.minExclusive ? "> " : ">= ") + numberText(r.min);
    else t = numberText(r.min) + ".." + numberText(r.max);
    return r.note.empty() ? t : t + " (" + r.note + ")";
}

bool inRange(const FlagRule& r, double v)
{
    if (!std::isfinite(v)) return false;
    if (r.minExclusive ? !(v > r.min) : !(v >= r.min)) return false;
    return v <= r.max;
}

} // namespace

FlagRules& flagRules(const CLI::App& cmd)
{
    return tables()[&cmd];
}

void verifyFlagRules(const CLI::App& app)
{
    std::string missing;
    for (const CLI::App* cmd : app.get_subcommands({})) {
        const FlagRules& rules = tables()[cmd];
        for (const CLI::Option* opt : cmd->get_options()) {
            if (opt == cmd->get_help_ptr() || opt == cmd->get_help_all_ptr()) continue;
            if (!rules.find(nameOf(*opt))) missing += " " + cmd->get_name() + " " + nameOf(*opt);
        }
    }
    if (!missing.empty()) throw std::logic_error("options without a rule in flag_rules:" + missing);
}

void checkFlags(const CLI::App& cmd, uint32_t facets, const std::string& run)
{
    const FlagRules& rules = tables()[&cmd];
    std::vector<std::pair<const CLI::Option*, const FlagRule*>> given;
    for (const CLI::Option* opt : cmd.get_options()) {
        if (opt->count() == 0 || opt == cmd.get_help_ptr()) continue;
        const FlagRule* rule = rules.find(nameOf(*opt));
        if (!rule) throw std::logic_error("option " + nameOf(*opt) + " of " + cmd.get_name() + " has no rule");
        given.emplace_back(opt, rule);
    }
    for (const auto& [opt, rule] : given)
        if (rule->facets != 0 && (rule->facets & facets) == 0)
            throw UsageError(rule->flag + " applies to " + rule->where + ", not to " + run + ": drop it");
    for (const auto& [opt, rule] : given) {
        if (!rule->ranged) continue;
        for (const std::string& text : opt->results()) {
            size_t used = 0;
            double v = 0.0;
            try {
                v = std::stod(text, &used);
            } catch (const std::exception&) {
                used = 0;
            }
            if (used == 0 || used != text.size() || !inRange(*rule, v))
                throw UsageError(rule->flag + " must be " + rangeText(*rule) + ", got " + text);
        }
    }
}

bool litRender(RenderMode mode, bool shadows)
{
    return mode == RenderMode::First || (mode == RenderMode::Accumulate && shadows);
}

uint32_t renderFacets(const std::string& modeName, bool shadows, bool rotation)
{
    const RenderMode mode = parseRenderMode(modeName);
    uint32_t f = litRender(mode, shadows) ? kLitRender : 0u;
    if (mode == RenderMode::First) f |= kFirstHit;
    if (mode == RenderMode::Accumulate) f |= kAccumulate;
    if (!rotation) f |= kAimedCamera;
    return f;
}

} // namespace vdbvox::cli
