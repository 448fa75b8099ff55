-- Tests of scripts/lib/study.lua (run by bws_lua_test_runner: 0.1 s steps, a
-- cycle of each leg every second, the right leg paretic with stance 58 %, the
-- left 62 %, so the stance symmetry index is 100 * 4 / 60 = 6.67 %).
local study = require("study")

expect_eq(study.support_ratio_for("III"), 0.4, "Lovett III")
expect_eq(study.support_ratio_for("IV"), 0.2, "Lovett IV")
expect_eq(study.support_ratio_for(""), 0.2, "healthy")
expect_eq(study.counted_side(), "right", "the paretic leg of the test subject")

-- Lift settings go through the envelope (the fake clips the ratio at 0.6).
study.lift { mode = "blend", ratio = 0.3, beta = 0.25 }
local st = bws.lift.status()
expect_eq(st.mode, "blend")
expect_near(st.support_ratio, 0.3, 1e-12)
expect_near(st.beta, 0.25, 1e-12)
study.lift { ratio = 0.9 }
expect_near(bws.lift.status().support_ratio, 0.6, 1e-12, "clipped ratio")

-- Speed: granted at once by the fake, so the wait returns at once.
expect_near(study.speed(1.0, 0.1), 1.0, 1e-12)
expect_near(study.speed(3.0), 2.0, 1e-12, "clipped speed")

-- Conditions.
local t0 = bws.clock.now()
expect_eq(study.wait_until { seconds = 0.5, cycles = 100 }, "seconds")
expect_near(bws.clock.now() - t0, 0.5, 0.11, "waited half a second")
local c0 = bws.kinematics.cycles_completed("right")
expect_eq(study.wait_until { cycles = 3 }, "cycles")
expect_eq(bws.kinematics.cycles_completed("right") - c0, 3, "three cycles of the paretic leg")
expect_eq(study.wait_until { symmetry_below = 10, seconds = 60 }, "symmetry")
expect_near(study.latest().symmetry, 100 * 4 / 60, 1e-9)
-- The paretic hip ROM grows by a degree a cycle: 30 + index.
expect_eq(study.wait_until { rom = { joint = "hip", leg = "paretic", above = 40 }, seconds = 60 }, "rom")
expect_eq(study.latest().paretic.hip_rom_deg > 40, true)
expect_eq(study.wait_until { safety = "hold", seconds = 1 }, "seconds", "no safety event")

-- A blend ramped over 4 cycles: 0 -> 1 in quarter steps, one per cycle.
c0 = bws.kinematics.cycles_completed("right")
study.ramp_beta(0.0, 1.0, 4)
expect_near(bws.lift.status().beta, 1.0, 1e-12)
expect_eq(bws.kinematics.cycles_completed("right") - c0, 4)
study.ramp_beta(1.0, 0.5, 0)
expect_near(bws.lift.status().beta, 0.5, 1e-12, "ramp over no cycles")

-- Capture of 2 cycles.
c0 = bws.kinematics.cycles_completed("right")
study.capture("segment-a", 2)
expect_eq(bws.kinematics.cycles_completed("right") - c0, 2)

-- Rest: constant BWS, belt stopped, for the time asked.
t0 = bws.clock.now()
study.rest(2, 0.2)
expect_eq(bws.lift.status().mode, "constant")
expect_near(bws.treadmill.speed(), 0.0, 1e-12)
expect_near(bws.clock.now() - t0, 2.0, 0.11)
