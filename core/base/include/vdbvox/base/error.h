// error.h — the one exception type of the project and the always-on check.
//
// Runs on: host only.  Libraries throw vdbvox::Error with a sentence a user can
// act on (which file, where in it, what was expected); the tool catches it and
// exits non-zero.  Never use from device code.
#pragma once

#include <stdexcept>
#include <string>
#include <sstream>

namespace vdbvox {

/// An error the user can act on. what() is the complete sentence to print.
class Error : public std::runtime_error {
public:
    explicit Error(const std::string& message) : std::runtime_error(message) {}
};

/// A command-line usage error (bad flag value): the tool exits with code 2.
class UsageError : public Error {
public:
    explicit UsageError(const std::string& message) : Error(message) {}
};

/// The file system refused: a missing file, a folder where a file was
/// expected, a file that cannot be opened, created or renamed.  The tool exits
/// 1 as for any Error; the Python module raises OSError (FileNotFoundError for
/// a missing file) with the same sentence.
class FileError : public Error {
public:
    enum class Kind { NotFound, Other };
    explicit FileError(const std::string& message, Kind kind = Kind::Other) : Error(message), mKind(kind) {}
    Kind kind() const { return mKind; }

private:
    Kind mKind;
};

/// An allocation refused before it was made because it would exceed the
/// memory budget (MemoryBudget::require).  Python: MemoryError.
class MemoryLimitError : public Error {
public:
    explicit MemoryLimitError(const std::string& message) : Error(message) {}
};

/// The user interrupted the work (Ctrl-C): the tool exits with code 130.
class Interrupted : public Error {
public:
    explicit Interrupted(const std::string& message) : Error(message) {}
};

namespace detail {
template <class... Parts>
std::string concat(const Parts&... parts)
{
    std::ostringstream out;
    (out << ... << parts);
    return out.str();
}
} // namespace detail

} // namespace vdbvox

/// Always-on check: throws vdbvox::Error built from the streamed message parts.
#define VDBVOX_CHECK(cond, ...)                                                                                        \
    do {                                                                                                               \
        if (!(cond)) throw ::vdbvox::Error(::vdbvox::detail::concat(__VA_ARGS__));                                     \
    } while (false)
