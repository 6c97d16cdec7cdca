-- camdyn.train: the Lua side of the paper's valve train: train:with{} (a
-- changed copy), its summary (print(train)) and train:explain() (lua/explain.lua).
-- train:draw and train:animate are in draw.lua; train:state's and
-- train:jump_speed's REPL labels in labels.lua.
local camdyn, internal = ...
local T = internal.types
local fmt = internal.fmt
local mm = fmt.mm

---------------------------------------------------------------- models
-- Is x a model a run or a study can use (a train or a compliant train)?
function internal.is_model(x)
  local mt = getmetatable(x)
  return mt ~= nil and (mt == internal.types.Train or mt == internal.types.Compliant)
end

---------------------------------------------------------------- what-if copies
local train_mt = T.Train
local tmethods = train_mt.__index

local function deep_merge(base, changes)
  local out = {}
  for k, v in pairs(base) do out[k] = v end
  for k, v in pairs(changes) do
    if type(v) == "table" and type(out[k]) == "table" and getmetatable(v) == nil then
      out[k] = deep_merge(out[k], v)
    else
      out[k] = v
    end
  end
  return out
end

-- train:with{...}: a changed copy; nested tables merge, the rest is kept.
function tmethods.with(train, changes)
  if type(changes) ~= "table" then
    internal.raise("train:with: changes must be a table such as {spring = {stiffness = 15e3}} (got " .. type(changes) .. ")")
  end
  -- the constructor's complaint, under the name the user called
  local ok, copy = pcall(camdyn.valvetrain, deep_merge(train:params(), changes))
  if not ok then internal.raise((tostring(copy):gsub("^camdyn%.valvetrain: ", "train:with: "))) end
  return copy
end

---------------------------------------------------------------- summary
train_mt.__tostring = function(tr)
  local p, k = tr:params(), tr:terms()
  local r, s = p.rocker, p.spring
  local head = "valvetrain  " .. tostring(tr:cam()):gsub("^cam%s+", ""):gsub("\n", " ")
  local lines = {
    fmt.wrap(head),
    string.format("  cam_inertia  %s kg m²   tappet_mass  %s g   valve_mass  %s g",
      fmt.sci(p.cam_inertia or 0), fmt.num((p.tappet_mass or 0) * 1e3, 3), fmt.num((p.valve_mass or 0) * 1e3, 3)),
    string.format("  rocker  I %s kg m², l1 %s, l2 %s, %s", fmt.sci(r.inertia or 0), mm(r.l1), mm(r.l2),
      r.small_angle == false and "exact (ψ' = y' φ'/(l1 cos ψ))" or "small-angle (the paper's)"),
    string.format("  spring  %s kN/m, preload %s", fmt.num(s.stiffness / 1e3, 4), mm(s.preload or 0)),
    string.format("  B = %s kg reduced to the tappet%s, lever ratio l2/l1 = %s", fmt.num(k.B, 4),
      r.small_angle == false and " at zero lift" or "", fmt.num(k.ratio, 4)),
  }
  if type(p.gas_force) == "function" then
    lines[#lines + 1] = "  gas force F(phi) from a function (sampled at 720 angles)"
  elseif (p.gas_force or 0) ~= 0 then
    lines[#lines + 1] = "  gas force " .. fmt.num(p.gas_force, 4) .. " N"
  end
  return table.concat(lines, "\n")
end

---------------------------------------------------------------- explain
-- train:explain(): the equation of motion with this train's numbers;
-- {steps = true} the paper's derivation step by step (lua/explain.lua).
tmethods.explain = require("camdyn.explain").explain
