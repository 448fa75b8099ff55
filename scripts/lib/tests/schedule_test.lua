-- Tests of scripts/lib/schedule.lua (run by bws_lua_test_runner).
local schedule = require("schedule")

-- ramp: 0.4 -> 1.0 m/s over 3 s in 1 s steps.
local r = schedule.ramp(0.4, 1.0, 3, 1)
expect_eq(#r, 4, "ramp entries")
for i, e in ipairs(r) do
  expect_near(e.t, i - 1, 1e-12, "ramp t")
  expect_near(e.value, 0.4 + 0.2 * (i - 1), 1e-12, "ramp value")
end

-- A step that does not divide the duration ends exactly at the duration.
local odd = schedule.ramp(1.0, 0.0, 1.0, 0.3)
expect_eq(#odd, 5, "uneven ramp entries")
expect_near(odd[#odd].t, 1.0, 1e-12, "uneven ramp end")
expect_near(odd[#odd].value, 0.0, 1e-12, "uneven ramp end value")
-- 1.0 / 0.1 must not give a tiny extra step from rounding.
expect_eq(#schedule.ramp(0, 1, 1.0, 0.1), 11, "ramp 0.1 s steps")
expect_eq(schedule.ramp(0.5, 0.9, 0, 1), { { t = 0, value = 0.9 } }, "zero-length ramp")

-- steps and value_at.
local s = schedule.steps({ 0.6, 0.8, 1.0 }, 60, 10)
expect_eq(s, { { t = 10, value = 0.6 }, { t = 70, value = 0.8 }, { t = 130, value = 1.0 } })
expect_eq(schedule.value_at(s, 5), nil, "before the first step")
expect_eq(schedule.value_at(s, 10), 0.6)
expect_eq(schedule.value_at(s, 129.9), 0.8)
expect_eq(schedule.value_at(s, 1e6), 1.0)
expect_eq(schedule.duration(s), 130)

-- Bad input names the function and the value.
expect_error(function() schedule.ramp(0, 1, -1, 0.1) end, "schedule.ramp: duration must be >= 0, got -1")
expect_error(function() schedule.ramp(0, 1, 1, 0) end, "schedule.ramp: step must be > 0, got 0")
expect_error(function() schedule.ramp(0, "fast", 1, 0.1) end, "schedule.ramp: to must be a finite number, got fast")
expect_error(function() schedule.steps({}, 1) end, "schedule.steps: levels must be a non-empty list")
expect_error(function() schedule.steps({ 1, 0 / 0 }, 1) end, "levels[2] must be a finite number")

-- run: plays a speed ramp on the (fake) treadmill, waiting between entries.
local t0 = bws.clock.now()
local applied = {}
schedule.run(schedule.ramp(0.0, 1.0, 2, 1), function(v)
  applied[#applied + 1] = v
  bws.treadmill.set_speed(v)
end)
expect_eq(applied, { 0.0, 0.5, 1.0 }, "run applies every entry")
expect_near(bws.treadmill.speed(), 1.0, 1e-12, "treadmill at the last value")
expect_near(bws.clock.now() - t0, 2.0, 0.15, "run took the schedule's duration (0.1 s steps)")
