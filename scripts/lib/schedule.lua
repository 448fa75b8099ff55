-- Speed (or any set-point) schedules for protocols: lists of {t = s, value = v}
-- entries, sorted by t, meaning "from time t on, use value". Build them with
-- ramp/steps, query them with value_at, and play them with run inside a
-- protocol's main chunk (run waits with bws.wait.seconds).
local schedule = {}

local function check_number(v, name, fname)
  if type(v) ~= "number" or v ~= v or v == math.huge or v == -math.huge then
    error(("%s: %s must be a finite number, got %s"):format(fname, name, tostring(v)), 3)
  end
end

--- A linear ramp from `from` to `to` over `duration` seconds in steps of
--- `step` seconds: entries at t = 0, step, 2 step, ... and exactly at duration.
function schedule.ramp(from, to, duration, step)
  check_number(from, "from", "schedule.ramp")
  check_number(to, "to", "schedule.ramp")
  check_number(duration, "duration", "schedule.ramp")
  check_number(step, "step", "schedule.ramp")
  if duration < 0 then error("schedule.ramp: duration must be >= 0, got " .. duration, 2) end
  if step <= 0 then error("schedule.ramp: step must be > 0, got " .. step, 2) end
  if duration == 0 then return { { t = 0, value = to } } end
  local list = {}
  -- Count steps with a tolerance so 1.0 / 0.1 gives 10 steps, not 11.
  local n = math.ceil(duration / step - 1e-9)
  for i = 0, n do
    local t = math.min(i * step, duration)
    list[#list + 1] = { t = t, value = from + (to - from) * t / duration }
  end
  return list
end

--- Levels held for `hold` seconds each, starting at `start` (default 0).
function schedule.steps(levels, hold, start)
  if type(levels) ~= "table" or #levels == 0 then
    error("schedule.steps: levels must be a non-empty list of numbers", 2)
  end
  check_number(hold, "hold", "schedule.steps")
  if hold <= 0 then error("schedule.steps: hold must be > 0, got " .. hold, 2) end
  start = start or 0
  check_number(start, "start", "schedule.steps")
  local list = {}
  for i, v in ipairs(levels) do
    check_number(v, "levels[" .. i .. "]", "schedule.steps")
    list[#list + 1] = { t = start + (i - 1) * hold, value = v }
  end
  return list
end

--- The value in effect at time t (nil before the first entry).
function schedule.value_at(list, t)
  local value = nil
  for _, e in ipairs(list) do
    if e.t > t then break end
    value = e.value
  end
  return value
end

--- Total duration: the last entry's time.
function schedule.duration(list)
  return #list > 0 and list[#list].t or 0
end

--- Plays a schedule in a protocol: apply(value) at each entry's time, measured
--- from the call. Waits with bws.wait.seconds, so only from the main chunk.
function schedule.run(list, apply)
  if type(apply) ~= "function" then error("schedule.run: apply must be a function", 2) end
  local elapsed = 0
  for _, e in ipairs(list) do
    if e.t > elapsed then
      bws.wait.seconds(e.t - elapsed)
      elapsed = e.t
    end
    apply(e.value)
  end
end

return schedule
