-- The VCHA study protocol (the paper's §III): constant body-weight support
-- against VCHA (the lift follows the predicted CoM height), at 0.8, 1.0 and
-- 1.2 m/s, with a warm-up and rests, capturing 20 gait cycles per condition.
--
-- Constant BWS holds 20 % of body weight for Lovett level IV, 40 % for level
-- III. Each condition: change speed, settle for 5 cycles, capture 20 cycles of
-- the paretic leg, then rest 30 s at constant BWS.
local study = require "study"

local subject = bws.subject.info()
local r = study.support_ratio_for(subject.lovett)
local speeds = { 0.8, 1.0, 1.2 }
local strategies = { "constant", "vcha" }
local settle_cycles, capture_cycles, rest_s = 5, 20, 30

bws.protocol.log(("subject %s, Lovett %s: constant BWS at r = %.1f"):format(subject.pseudonym, subject.lovett, r))

-- Constant BWS as the paper compares it: force control alone, without the
-- engine's default feed-forward of the predicted CoM velocity (gamma = 0,
-- docs/motion.md). VCHA tracks the prediction by position and is unaffected.
bws.lift.set_gains { prediction_feedforward = 0 }

study.phase("warm-up", function()
  study.lift { mode = "constant", ratio = r }
  study.speed(0.8, 0.1)
  study.wait_until { seconds = 60 }
end)

for i, speed in ipairs(speeds) do
  for j, strategy in ipairs(strategies) do
    local name = ("%s-%.1f"):format(strategy, speed)
    study.phase(name, function()
      study.lift { mode = "constant", ratio = r }
      study.speed(speed, 0.1)
      if strategy == "vcha" then study.lift { mode = "vcha" } end
      study.wait_until { cycles = settle_cycles }
      study.capture(name, capture_cycles)
    end)
    if not (i == #speeds and j == #strategies) then study.rest(rest_s, r) end
  end
end

study.rest(rest_s, r)
