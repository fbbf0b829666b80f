// progress.h — a progress bar on stderr for work that may take over a second
// (voxelizing, generating, rendering, meshing, animation frames).
//
// Runs on: host.  advance() is thread-safe and cheap (one relaxed atomic add;
// drawing is throttled to ~10 Hz by whichever thread gets the draw lock).
// Shown only when stderr is a terminal and the work has run for a second, so
// pipes, logs and CI stay quiet.  VDBVOX_PROGRESS=always shows it at once,
// =never hides it.  Work that is interrupted (Ctrl-C) also stops here: long
// loops call advance(), which polls the interrupt flag for them.
#pragma once

#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>

namespace vdbvox {

class Progress {
public:
    Progress(std::string label, uint64_t total);
    ~Progress();
    Progress(const Progress&) = delete;
    Progress& operator=(const Progress&) = delete;

    /// Adds `n` units of finished work; throws vdbvox::Interrupted after Ctrl-C.
    void advance(uint64_t n = 1);
    /// Marks the work complete (the bar shows 100% and ends its line).
    void finish();

    /// Bars made on this thread while a value lives are never drawn (they
    /// still poll Ctrl-C): `vdbvox batch` runs many jobs at once under one
    /// bar of its own, and their bars would overwrite it.
    class QuietScope {
    public:
        QuietScope();
        ~QuietScope();
        QuietScope(const QuietScope&) = delete;
        QuietScope& operator=(const QuietScope&) = delete;

    private:
        bool mWasQuiet;
    };

private:
    void draw(bool final);

    std::string mLabel;
    uint64_t mTotal;
    std::atomic<uint64_t> mDone{0};
    std::atomic<int64_t> mNextDrawNs{0};
    int64_t mStartNs;
    std::mutex mDrawing;
    bool mEnabled;
    bool mAlways;
    bool mDrawn = false;
    bool mFinished = false;
};

} // namespace vdbvox
