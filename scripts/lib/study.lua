--- Building blocks for protocol scripts: phases, lift strategies, speed
--- changes, blends ramped over cycles, conditions and capture directives, so
--- that a protocol reads like the study plan it implements (DESIGN.md §7).
---
--- Every request goes through the session's safety envelope: what was granted
--- is returned, and a clipped request is reported on BWS_SAFETY (and fails
--- `bws check`). Waiting functions yield, so call them from the protocol's
--- main chunk, never from an on_cycle / on_safety callback.
local study = {}

-- The latest gait state, kept by one cycle handler and one safety handler.
local latest = { paretic = nil, nonparetic = nil, symmetry = nil, safety = "normal", cause = "" }
bws.on_cycle(function(ev)
  latest[ev.side] = ev
  if ev.paretic then latest.paretic = ev else latest.nonparetic = ev end
  if ev.stance_symmetry_pct ~= nil then latest.symmetry = ev.stance_symmetry_pct end
end)
bws.on_safety(function(state, cause)
  latest.safety = state
  latest.cause = cause
end)

--- The latest cycle of each leg ("right", "left", "paretic", "nonparetic"),
--- the latest stance symmetry index [%] and the safety state.
function study.latest() return latest end

--- The leg the study counts cycles on: the paretic leg, or the right leg of a
--- subject without one.
function study.counted_side()
  local side = bws.subject.info().paretic_side
  if side == "none" then return "right" end
  return side
end

--- The paper's constant-BWS support for a Lovett level: 40 % of body weight
--- for level III, 20 % for level IV and above (and for healthy subjects).
function study.support_ratio_for(lovett)
  if lovett == "I" or lovett == "II" or lovett == "III" then return 0.4 end
  return 0.2
end

--- Runs body() as a named phase (BWS_PROTOCOL phase start).
function study.phase(name, body)
  bws.protocol.phase(name)
  if body then body() end
end

--- Sets the lift strategy: {mode = "constant"|"vcha"|"blend", ratio = r,
--- beta = b, offset = m}; fields left out keep their value.
function study.lift(settings)
  if settings.ratio ~= nil then bws.lift.set_support_ratio(settings.ratio) end
  if settings.beta ~= nil then bws.lift.set_beta(settings.beta) end
  if settings.offset ~= nil then bws.lift.set_height_offset(settings.offset) end
  if settings.mode ~= nil then bws.lift.set_mode(settings.mode) end
end

--- Changes the belt speed with a ramp [m/s^2] (default 0.1) and waits until
--- the belt is there (within 0.01 m/s). Returns the granted speed.
function study.speed(mps, ramp)
  local granted = bws.treadmill.set_speed(mps, ramp or 0.1)
  bws.wait.condition(function() return math.abs(bws.treadmill.speed() - granted) < 0.01 end)
  return granted
end

--- Ramps the blend from `from` to `to` over n cycles of the counted leg,
--- one step per cycle (n = 0: at once).
function study.ramp_beta(from, to, n)
  if n <= 0 then
    bws.lift.set_beta(to)
    return
  end
  local side = study.counted_side()
  for i = 0, n do
    bws.lift.set_beta(from + (to - from) * i / n)
    if i < n then bws.wait.cycles(1, side) end
  end
end

--- Waits until the first of several conditions holds and returns its name:
---   cycles = N           N more cycles of the counted leg
---   seconds = S          S seconds
---   rom = {joint = "hip"|"knee", leg = "paretic"|"nonparetic"|"right"|"left", above = DEG | below = DEG}
---   symmetry_below = P   the stance symmetry index under P %
---   safety = STATE       the safety state reaches STATE ("degrade", "hold", "stop") or worse
local severity = { normal = 0, degrade = 1, hold = 2, stop = 3 }
function study.wait_until(conditions)
  local start_cycles = bws.kinematics.cycles_completed(study.counted_side())
  local start_s = bws.clock.now()
  local side = study.counted_side()
  local fired
  bws.wait.condition(function()
    if conditions.cycles and bws.kinematics.cycles_completed(side) - start_cycles >= conditions.cycles then
      fired = "cycles"
    elseif conditions.seconds and bws.clock.now() - start_s >= conditions.seconds then
      fired = "seconds"
    elseif conditions.rom then
      local r = conditions.rom
      local ev = latest[r.leg or "paretic"]
      if ev then
        local value = (r.joint == "hip") and ev.hip_rom_deg or ev.knee_rom_deg
        if (r.above and value > r.above) or (r.below and value < r.below) then fired = "rom" end
      end
    end
    if not fired and conditions.symmetry_below and latest.symmetry and latest.symmetry < conditions.symmetry_below then
      fired = "symmetry"
    end
    if not fired and conditions.safety and (severity[latest.safety] or 0) >= (severity[conditions.safety] or 9) then
      fired = "safety"
    end
    return fired ~= nil
  end)
  return fired
end

--- Captures n cycles of the counted leg as a named segment.
function study.capture(name, n)
  bws.capture.start(name)
  bws.wait.cycles(n, study.counted_side())
  bws.capture.stop()
end

--- Rest: the belt slows to `mps` (default 0: stopped) for `seconds`, the lift
--- keeps constant BWS at ratio r.
function study.rest(seconds, r, mps)
  bws.protocol.phase("rest")
  bws.lift.set_mode("constant")
  if r then bws.lift.set_support_ratio(r) end
  study.speed(mps or 0.0, 0.2)
  bws.wait.seconds(seconds)
end

return study
