-- A blend study (the paper's future work): at 1.0 m/s, the lift moves from
-- constant BWS (beta = 0) to VCHA (beta = 1) in steps held for 20 cycles each,
-- ramping between steps over 5 cycles, and falls back to constant BWS if the
-- stance symmetry gets worse than 25 % or the supervisor degrades.
local study = require "study"

local r = study.support_ratio_for(bws.subject.info().lovett)
local steps = { 0.25, 0.5, 0.75, 1.0 }

study.phase("warm-up", function()
  study.lift { mode = "constant", ratio = r }
  study.speed(1.0, 0.1)
  study.wait_until { seconds = 30 }
end)

study.phase("blend", function()
  study.lift { mode = "blend", beta = 0.0, ratio = r }
  local beta = 0.0
  for _, target in ipairs(steps) do
    study.ramp_beta(beta, target, 5)
    beta = target
    bws.capture.start(("beta-%.2f"):format(beta))
    local why = study.wait_until { cycles = 20, safety = "degrade" }
    bws.capture.stop()
    if why == "safety" then
      bws.protocol.log("safety event: back to constant BWS")
      break
    end
    local sym = study.latest().symmetry
    if sym and sym > 25 then
      bws.protocol.log(("stance symmetry %.1f %% above 25 %%: back to constant BWS"):format(sym))
      break
    end
  end
end)

study.rest(20, r)
