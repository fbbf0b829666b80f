// stopwatch.h — wall-clock interval timer for the statistics.  Runs on: host.
#pragma once

#include <chrono>

namespace vdbvox {

class Stopwatch {
public:
    Stopwatch() : mStart(std::chrono::steady_clock::now()) {}
    void restart() { mStart = std::chrono::steady_clock::now(); }
    double milliseconds() const
    {
        return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - mStart).count();
    }

private:
    std::chrono::steady_clock::time_point mStart;
};

} // namespace vdbvox
