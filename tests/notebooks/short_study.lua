-- A short version of protocols/vcha_study.lua for the notebook tests: one
-- speed, constant BWS against VCHA, 10 captured cycles each, so a session takes
-- a few seconds to simulate and its CSV files stay small.
local study = require "study"

local r = study.support_ratio_for(bws.subject.info().lovett)

study.phase("warm-up", function()
  study.lift { mode = "constant", ratio = r }
  study.speed(1.0, 0.2)
  study.wait_until { cycles = 3 }
end)

study.phase("constant-1.0", function()
  study.lift { mode = "constant", ratio = r }
  study.wait_until { cycles = 2 }
  study.capture("constant-1.0", 10)
end)

study.phase("vcha-1.0", function()
  study.lift { mode = "vcha" }
  study.wait_until { cycles = 3 }
  study.capture("vcha-1.0", 10)
end)

study.rest(3, r)
