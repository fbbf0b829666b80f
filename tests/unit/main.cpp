// test_main_backends.cpp — registers every linked backend before any test runs.
#include "backends.h"

#include <gtest/gtest.h>

namespace {
class RegisterBackends : public ::testing::Environment {
public:
    void SetUp() override { vdbvox::registerAllBackends(); }
};
[[maybe_unused]] ::testing::Environment* const kRegistered = ::testing::AddGlobalTestEnvironment(new RegisterBackends);
} // namespace
