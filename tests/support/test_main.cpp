// main() of every gtest binary (instead of GTest::gtest_main).
//
// Why: when a fixture's SetUpTestSuite fails, googletest does not run the
// suite's tests but reports each as skipped ("[  SKIPPED ]"), and CMake's
// gtest_discover_tests tells CTest that this text means a skip, which CTest
// ranks above the failed exit code. So a broken fixture passed as six
// skipped tests from 2026-12-18 on (EstimationCli), in both CI passes. The
// skip regular expression cannot be taken back (set_tests_properties adds
// to it), so the run ends here instead, as a failure, before googletest
// skips the first test: the set-up's own failure is already printed above.
// The suite's TearDownTestSuite does not run then.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>

namespace {

class SuiteSetUpFailureFailsTheRun : public ::testing::EmptyTestEventListener {
  void OnTestStart(const ::testing::TestInfo& test) override {
    const ::testing::TestSuite* suite = ::testing::UnitTest::GetInstance()->current_test_suite();
    // A suite's own result records only what failed outside its tests:
    // SetUpTestSuite here, before any of them ran.
    if (suite == nullptr || !suite->ad_hoc_test_result().Failed()) return;
    std::printf("bws_test_main: %s.%s cannot run: SetUpTestSuite of %s failed (above)\n", test.test_suite_name(),
                test.name(), test.test_suite_name());
    std::fflush(stdout);
    std::_Exit(1);
  }
};

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  // Appended after the default printer, which has printed "[ RUN      ]" by then.
  ::testing::UnitTest::GetInstance()->listeners().Append(new SuiteSetUpFailureFailsTheRun);
  return RUN_ALL_TESTS();
}
