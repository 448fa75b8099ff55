// SIGINT / SIGTERM only set a flag; the loop turns it into an operator pause,
// so the supervisor goes to hold (lift decelerates and holds) rather than the
// process dying mid-motion.
#include "rig.hpp"
#include "session/supervisor/shutdown.hpp"

#include <gtest/gtest.h>

#include <csignal>

namespace bws::supervisor {
namespace {

void expect_signal_pauses(int signal_number) {
  install_shutdown_handlers();
  clear_shutdown_request();
  test::Rig r;
  r.run_until(r.in.t_us + 10'000);
  ASSERT_FALSE(shutdown_requested());

  ASSERT_EQ(std::raise(signal_number), 0);  // the process survives: the handler only sets the flag
  EXPECT_TRUE(shutdown_requested());

  // The loop's poll: shutdown is an operator pause.
  r.in.operator_pause = shutdown_requested();
  r.step();
  EXPECT_EQ(r.sup.state(), SafeState::Hold);
  const auto ts = r.drain();
  ASSERT_EQ(ts.size(), 1u);
  EXPECT_EQ(ts[0].fault, Fault::OperatorPause);
  EXPECT_EQ(ts[0].to, SafeState::Hold);
  clear_shutdown_request();
  EXPECT_FALSE(shutdown_requested());
}

TEST(Shutdown, SigintBecomesAPause) { expect_signal_pauses(SIGINT); }
TEST(Shutdown, SigtermBecomesAPause) { expect_signal_pauses(SIGTERM); }

}  // namespace
}  // namespace bws::supervisor
