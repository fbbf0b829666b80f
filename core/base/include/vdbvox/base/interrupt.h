// interrupt.h — Ctrl-C and SIGTERM as a flag that long work polls.
//
// Runs on: host.  The first signal sets a lock-free flag; long loops poll it
// (throwIfInterrupted, or Progress::advance for them), so the work unwinds,
// temporary files are removed and no output is replaced.  A second signal
// ends the process at once (the default action, re-raised).
#pragma once

namespace vdbvox {

/// Installs the handler for SIGINT (and SIGTERM where it exists).
void installInterruptHandler();
bool interruptRequested();
/// Throws vdbvox::Interrupted ("interrupted while <what>") once a signal arrived.
void throwIfInterrupted(const char* what);
/// For tests: raise or clear the flag as a signal would.
void setInterruptRequested(bool value);

/// Our SIGINT handler for as long as one value lives, then whatever handler
/// was there before (an embedding interpreter's: the Python module wraps each
/// long call in one, so Ctrl-C stops the work without the interpreter having
/// to run).  Nested and concurrent scopes share one installation: the first
/// installs and clears the flag, the last restores.  interrupted() tells
/// whether a signal arrived while the scope lived.
class ScopedInterruptHandler {
public:
    ScopedInterruptHandler();
    ~ScopedInterruptHandler();
    ScopedInterruptHandler(const ScopedInterruptHandler&) = delete;
    ScopedInterruptHandler& operator=(const ScopedInterruptHandler&) = delete;
    bool interrupted() const { return interruptRequested(); }
};

} // namespace vdbvox
