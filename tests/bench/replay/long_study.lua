-- A ~30-minute study for the replay benchmark (bench_replay_protocol): the
-- VCHA study's conditions (constant BWS against VCHA at 0.8, 1.0 and 1.2 m/s)
-- three times over, 40 captured cycles each, with 20 s rests (30 minutes). Long enough
-- that a replay's fixed costs (model load, log hashing) do not flatter it.
local study = require "study"

local r = study.support_ratio_for(bws.subject.info().lovett)

study.phase("warm-up", function()
  study.lift { mode = "constant", ratio = r }
  study.speed(0.8, 0.1)
  study.wait_until { seconds = 60 }
end)

for round = 1, 3 do
  for _, speed in ipairs { 0.8, 1.0, 1.2 } do
    for _, strategy in ipairs { "constant", "vcha" } do
      local name = ("%s-%.1f-%d"):format(strategy, speed, round)
      study.phase(name, function()
        study.lift { mode = "constant", ratio = r }
        study.speed(speed, 0.1)
        if strategy == "vcha" then study.lift { mode = "vcha" } end
        study.wait_until { cycles = 5 }
        study.capture(name, 40)
      end)
      study.rest(20, r)
    end
  end
end
