-- examples/paper_figures.lua writes the paper's figures (Figs. 6-9) as SVG and
-- PDF files with captions naming the figure, into the folder it is given.
local T = dofile((arg[0]:match("^(.*)/") or ".") .. "/check.lua")
local exe = arg[-1]
if exe:sub(1, 1) ~= "/" and os.getenv("PWD") then exe = os.getenv("PWD") .. "/" .. exe end
local example = arg[0]:match("^(.*)/tests/lua/") .. "/examples/paper_figures.lua"
local function q(s) return "'" .. s:gsub("'", "'\\''") .. "'" end
local function slurp(path)
  local f = io.open(path, "rb")
  if not f then return nil end
  local s = f:read("a")
  f:close()
  return s
end

local dir = os.tmpname()
os.remove(dir)
local p = io.popen(string.format("COLUMNS=80 %s %s %s 2>&1", q(exe), q(example), q(dir .. "/figs")))
local out = p:read("a")
T.ok(p:close(), "the example runs:\n" .. out)

-- in the terminal: each figure with its caption, within 80 columns
for _, cap in ipairs{"Fig. 6: angular velocity of the cam", "Fig. 7: valve CM position, velocity and acceleration",
  "Fig. 8: spring force, spring deformation, deformation velocity", "Fig. 9: valve CM position"} do
  T.ok(out:find(cap, 1, true), "terminal caption " .. cap)
end
for line in out:gmatch("[^\n]+") do
  if not line:find(dir, 1, true) then T.ok(utf8.len(line) <= 80, "fits 80 columns: " .. line) end
end
T.ok(not out:find("J(φ)", 1, true), "the example's own printout is not repeated")

-- the files: SVG and PDF need gnuplot (the terminal figures above do not)
if T.have("gnuplot") then
  local files = {
    {"fig6_cam_angular_velocity", "Fig. 6", {"omega"}},
    {"fig7_valve_position_velocity_acceleration", "Fig. 7", {"valve.z", "valve.v", "valve.a"}},
    {"fig8_spring_force_deformation_velocity", "Fig. 8", {"spring.force", "spring.deformation", "spring.velocity"}},
    {"fig9_valve_position", "Fig. 9", {"valve.z"}},
  }
  for _, f in ipairs(files) do
    local base = dir .. "/figs/" .. f[1]
    local svg, pdf = slurp(base .. ".svg"), slurp(base .. ".pdf")
    T.ok(svg and #svg > 1000, base .. ".svg exists and is not empty")
    T.ok(svg and svg:find("<svg", 1, true) and svg:find("</svg>", 1, true), base .. ".svg is a whole SVG")
    T.ok(svg and svg:find(f[2] .. ":", 1, true), base .. ".svg's caption names " .. f[2])
    for _, c in ipairs(f[3]) do T.ok(svg and svg:find(c, 1, true), base .. ".svg shows " .. c) end
    T.ok(pdf and #pdf > 1000 and pdf:sub(1, 5) == "%PDF-", base .. ".pdf exists and is a PDF")
    T.ok(pdf and pdf:find("%%EOF%s*$"), base .. ".pdf is complete")
    T.eq(slurp(base .. ".svg.tmp"), nil, "no temporary file left")
  end
  local caps = slurp(dir .. "/figs/captions.txt")
  T.ok(caps and caps:find("Fig. 6: angular velocity of the cam", 1, true) and caps:find("Fig. 9", 1, true),
    "captions.txt names the figures")
  -- the cam's speed breathes under the motor: Fig. 6 is not a flat line
  local dat = slurp(dir .. "/figs/fig6_cam_angular_velocity.dat")
  local lo, hi = math.huge, -math.huge
  for w in (dat or ""):gmatch("\n[%d.e+-]+\t([%d.e+-]+)") do
    local v = tonumber(w)
    lo, hi = math.min(lo, v), math.max(hi, v)
  end
  T.ok(hi - lo > 10 and lo > 300 and hi < 400, string.format("omega %g ... %g rad/s", lo, hi))
else
  T.skip("gnuplot not installed: the figures' SVG and PDF files not tested")
end
os.execute("rm -rf " .. q(dir))
T.done()
