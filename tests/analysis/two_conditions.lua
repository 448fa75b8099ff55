-- A short two-condition session for the analysis tests: constant BWS and then
-- VCHA at 0.8 m/s, 10 captured cycles each (paretic leg), 3 settling cycles
-- before each capture. About 60 s of session time, so the ASan build stays fast.
local study = require "study"

local r = study.support_ratio_for(bws.subject.info().lovett)

study.phase("constant", function()
  study.lift { mode = "constant", ratio = r }
  study.speed(0.8, 0.2)
  study.wait_until { cycles = 3 }
  study.capture("constant-0.8", 10)
end)

study.phase("vcha", function()
  study.lift { mode = "vcha" }
  study.wait_until { cycles = 3 }
  study.capture("vcha-0.8", 10)
end)
