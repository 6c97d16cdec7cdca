-- Valve timing as engines quote it (issue 23.2): opening and closing at a
-- check lift, duration, lobe centre, crank degrees, overlap and lobe
-- separation, and the train's timing at the valve (ratio, lash).
local T = dofile((arg[0]:match("^(.*)/") or ".") .. "/check.lua")
local U = camdyn.units
local mm, deg = U.mm, U.deg

-- an eccentric disc: y = e (1 - cos phi) crosses c at acos(1 - c/e)
local e = 5 * mm
local ecc = camdyn.cam.eccentric{radius = 20 * mm, eccentricity = e}
local t = ecc:timing{check = 1 * mm}
local a = math.acos(1 - 1 / 5)
T.near(t.open, a, 1e-9, "opens at acos(1 - c/e)")
T.near(t.close, 2 * math.pi - a, 1e-9, "closes symmetrically")
T.near(t.duration, 2 * math.pi - 2 * a, 2e-9, "duration at 1 mm")
T.near(t.centre, math.pi, 1e-9, "lobe centre")
T.near(t.duration_ca, 2 * t.duration, 1e-12, "four-stroke: crank degrees are twice the cam's")
T.near(ecc:timing{check = 1 * mm, four_stroke = false}.duration_ca, t.duration, 1e-12, "two-stroke: the same")
-- from TDC: the crank angle from the cam angle tdc, in (-360, 360]
local tt = ecc:timing{check = 1 * mm, tdc = math.pi}
T.near(tt.centre_ca, 0, 1e-9, "lobe centre at TDC")
T.near(tt.open_ca, 2 * (a - math.pi), 1e-9, "opens before TDC: negative crank angle")
T.ok(tostring(t):find("duration", 1, true) and tostring(t):find("° CA", 1, true), "prints in cam and crank degrees")

-- two valve cams on one crank: overlap and lobe separation by hand
local function lobe(start)
  return camdyn.cam.segments{base_radius = 15 * mm, {"dwell", start}, {"rise", 60 * deg, lift = 8 * mm, law = "poly4567"},
    {"return", 60 * deg, law = "poly4567"}, {"dwell", 240 * deg - start}}
end
local exhaust, intake = lobe(100 * deg), lobe(200 * deg)
local ti, te = intake:timing(), exhaust:timing()
T.near(ti.open, 200 * deg, 0.3 * deg, "intake opens where its rise starts (0 mm check)")
local o = camdyn.overlap(intake, exhaust)
T.near(o.separation, 100 * deg, 1e-6, "lobe separation: the centres 100 deg apart")
T.near(o.overlap_cam, te.close - ti.open, 1e-9, "overlap: intake opening to exhaust closing")
T.near(o.overlap, 2 * o.overlap_cam, 1e-12, "in crank degrees")
T.near(camdyn.overlap(intake, exhaust, {check = 1 * mm}).overlap, 0, 0, "no overlap at 1 mm")
T.ok(tostring(o):find("lobe separation 100.0°", 1, true), "overlap prints")

-- at the valve: lift r y - lash, so the cam crosses (check + lash) / r
local train = camdyn.valvetrain{cam = intake, cam_inertia = 1e-3, tappet_mass = 0.08,
  rocker = {inertia = 4e-5, l1 = 30 * mm, l2 = 45 * mm}, valve_mass = 0.1, spring = {stiffness = 30e3, preload = 8 * mm}}
local tv = train:timing{check = 1 * mm, lash = 0.2 * mm}
local tc = intake:timing{check = 1.2 * mm / 1.5}
T.near(tv.open, tc.open, 1e-12, "train:timing applies the ratio and the lash")
T.near(tv.max_lift, 1.5 * 8 * mm - 0.2 * mm, 1e-12, "valve lift at the valve")
local ct = train:compliant{link = {lash = 0.2 * mm}}
T.near(ct:timing{check = 1 * mm}.open, tc.open, 1e-12, "a compliant train uses its own lash")
-- plots against crank degrees
local hp = train:run{speed = 300, revolutions = 1}
local txt = hp:plot{"valve.z", x = "crank", text = true, height = 5}
T.ok(txt:find("crank angle, CA [deg]", 1, true) and txt:find("720", 1, true), "x = \"crank\": 0 to 720 °CA")
-- and CSV columns in crank degrees
local csvp = os.tmpname()
hp:csv(csvp, {"crank", "valve.z"})
local fh = io.open(csvp)
local head, first = fh:read("l"), fh:read("l")
local rows = 1
for _ in fh:lines() do rows = rows + 1 end
fh:close()
os.remove(csvp)
T.eq(head, "crank [deg CA],valve.z [m]", "h:csv with a crank column")
T.eq(first, "0,0", "it starts at 0 °CA")
T.eq(rows, #hp, "a row a sample")
T.raises(function() hp:csv(csvp, {"crank", "valve.zz"}) end, "h:csv", "valve.zz")
T.raises(function() ct:timing{check = 1 * mm, lash = 1} end, "ct:timing", "its own lash")
T.raises(function() ecc:timing{check = 20 * mm} end, "cam:timing", "not below the cam's largest lift")
T.raises(function() ecc:timing{chek = 1} end, "cam:timing", "unknown option 'chek'")
T.raises(function() ecc:timing{check = -1} end, "cam:timing", "check must be a lift >= 0")
T.raises(function() camdyn.overlap(ecc, 3) end, "camdyn.overlap", "exhaust must be a cam")
T.done()
