-- The paper's result figures for the example train (examples/paper_valve.lua),
-- in the terminal and as SVG and PDF files for slides:
--   Fig. 6  angular velocity of the cam
--   Fig. 7  valve CM position, velocity and acceleration
--   Fig. 8  spring force, spring deformation, spring deformation velocity
--   Fig. 9  valve CM position against time
-- The paper drove its Adams model and plotted against time; here the cam is
-- driven by the example's electric motor (stall 10 N m, no-load 3200 rpm),
-- so the cam's speed breathes with the valve load, and the figures show the
-- last two revolutions of a 0.2 s run, when the start has settled.
--
--   camdyn examples/paper_figures.lua [folder]     (default: ./figures)
--
-- Each figure is folder/figN_*.svg and .pdf, with the gnuplot script and data
-- beside it (figN_*.gp, .dat) for restyling; folder/captions.txt lists them.
local here = (arg and arg[0] or ""):match("^(.*)/") or "."
local folder = arg and arg[1] or "figures"

-- the example's train and its motor-driven run, without its printout
local env = setmetatable({}, {__index = _G})
local chunk = assert(loadfile(here .. "/paper_valve.lua", "t", env))
local print_ = print
print = function() end   -- train:explain() prints through the global
local ok, err = pcall(chunk)
print = print_
if not ok then error(err, 0) end
local hd = env.hd
local t1 = hd:info().t1
local h = hd:slice(t1 - 0.04, t1)

local figures = {
  {n = 6, file = "fig6_cam_angular_velocity", channels = {"omega"},
    caption = "Fig. 6: angular velocity of the cam"},
  {n = 7, file = "fig7_valve_position_velocity_acceleration", channels = {"valve.z", "valve.v", "valve.a"},
    caption = "Fig. 7: valve CM position, velocity and acceleration"},
  {n = 8, file = "fig8_spring_force_deformation_velocity",
    channels = {"spring.force", "spring.deformation", "spring.velocity"},
    caption = "Fig. 8: spring force, spring deformation, deformation velocity"},
  {n = 9, file = "fig9_valve_position", channels = {"valve.z"},
    caption = "Fig. 9: valve CM position"},
}
local where = "paper's valve train, motor drive (stall 10 N m, no-load 3200 rpm)"

-- the files need gnuplot; the terminal plots need nothing
local function have_gnuplot()
  local p = io.popen("command -v gnuplot 2>/dev/null")
  local found = p ~= nil and (p:read("a") or ""):match("%S") ~= nil
  if p then p:close() end
  return found
end
local gnuplot = have_gnuplot()
if gnuplot then
  local ok = os.execute("mkdir -p '" .. folder:gsub("'", "'\\''") .. "'")
  if not ok then error("paper_figures: cannot create the folder " .. folder, 0) end
end

local captions = {}
for _, fig in ipairs(figures) do
  local spec = {unit = "mm", title = fig.caption .. " (camdyn)"}
  for i, c in ipairs(fig.channels) do spec[i] = c end
  -- in the terminal: at most 80 columns, each figure within a 24-line screen
  print()
  print(fig.caption)
  print("  " .. where)
  local cols = tonumber(os.getenv("COLUMNS"))
  spec.width = cols and cols >= 20 and math.min(math.floor(cols), 80) or 80
  spec.height = #fig.channels == 1 and 10 or 4
  spec.title = nil
  h:plot(spec)
  -- as files: the caption names the paper's figure
  if gnuplot then
    local file = {unit = "mm", title = fig.caption .. " — camdyn, " .. where}
    for i, c in ipairs(fig.channels) do file[i] = c end
    for _, ext in ipairs{"svg", "pdf"} do
      file.file = folder .. "/" .. fig.file .. "." .. ext
      h:plot(file)
    end
    captions[#captions + 1] = string.format("%s.svg, %s.pdf\n  %s\n  %s, the last two revolutions of a 0.2 s run",
      fig.file, fig.file, fig.caption, where)
  end
end

if gnuplot then
  local path = folder .. "/captions.txt"
  local f = assert(io.open(path .. ".tmp", "w"))
  f:write("The paper's result figures, drawn by camdyn (examples/paper_figures.lua)\n\n",
    table.concat(captions, "\n\n"), "\n")
  f:close()
  assert(os.rename(path .. ".tmp", path))
  print(string.format("\nfigures in %s/: %d SVG and %d PDF files (captions.txt lists them)", folder,
    #figures, #figures))
else
  print("\ngnuplot is not installed (apt-get install gnuplot-nox): terminal figures only")
end
