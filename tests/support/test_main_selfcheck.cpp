// A suite whose SetUpTestSuite fails, for tests/support/check_test_main.cmake:
// under support/test_main.cpp its test must fail the run, not be skipped.
#include <gtest/gtest.h>

class SetUpFails : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { FAIL() << "the fixture could not be made"; }
};

TEST_F(SetUpFails, NeverRuns) { SUCCEED(); }
