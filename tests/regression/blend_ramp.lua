-- Regression scenario: a short session that exercises every request replay
-- must re-issue: constant BWS, a belt-speed change, a blend ramped over
-- cycles, VCHA, two capture segments and a protocol note.
local study = require "study"

study.phase("constant", function()
  study.lift { mode = "constant", ratio = 0.3 }
  study.speed(1.0, 0.2)
  bws.capture.start("constant-1.0")
  study.wait_until { cycles = 4 }
  bws.capture.stop()
end)

study.phase("blend", function()
  study.lift { mode = "blend", beta = 0.0, ratio = 0.3 }
  study.speed(1.2, 0.2)
  study.ramp_beta(0.0, 1.0, 3)
  bws.protocol.log("blend reached VCHA")
  study.lift { mode = "vcha" }
  bws.capture.start("vcha-1.2")
  study.wait_until { cycles = 4 }
  bws.capture.stop()
end)
