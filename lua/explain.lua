-- camdyn.explain: train:explain(), the paper's derivation with a train's own
-- numbers. The short form states the equation of motion and its terms; the
-- steps (steps = true) walk through the derivation the way the paper does it
-- (kinetic energy, A and B, Lagrange's equation, virtual work -> Q, the
-- equation of motion, the contact force) and end with one instant worked out
-- by hand, as text for the terminal or as LaTeX (beamer frames) for slides.
-- Every line of text fits 80 columns.
local camdyn, internal = ...
local fmt = internal.fmt
local units = camdyn.units
local M = {}

local WIDTH = 80

local function num(v, d) return fmt.num(v, d or 4) end
local function mm(v) return fmt.num(v / 1e-3, 4) .. " mm" end
-- a factor in a product: negative numbers in parentheses
local function fac(v) return v < 0 and ("(" .. num(v) .. ")") or num(v) end

-- LaTeX for a number: 4.000e-05 -> 4.000\times10^{-5}.
local function tnum(v, d)
  local s = num(v, d)
  local m, e = s:match("^(%-?[%d%.]+)e([%-+]%d+)$")
  if m then return string.format("%s\\times10^{%d}", m, tonumber(e)) end
  return s
end
local function tfac(v) return v < 0 and ("(" .. tnum(v) .. ")") or tnum(v) end

-- Breaks a line longer than WIDTH at ",  " or at spaces, indenting the rest.
local function wrap(line, indent)
  if utf8.len(line) <= WIDTH then return {line} end
  local out = {}
  local lead = line:match("^(%s*)")
  local cont = lead .. (indent or "  ")
  local rest = line
  while utf8.len(rest) > WIDTH do
    -- the last break point that keeps the first part within WIDTH
    local cut
    for pos in rest:gmatch("()  ?[^ ]") do
      if pos > #lead + 1 and utf8.len(rest:sub(1, pos - 1)) <= WIDTH then cut = pos end
    end
    if not cut then break end
    out[#out + 1] = (rest:sub(1, cut - 1):gsub("%s+$", ""))
    rest = cont .. rest:sub(cut):gsub("^%s+", "")
  end
  out[#out + 1] = rest
  return out
end

local function lines_out(list)
  local out = {}
  for _, l in ipairs(list) do
    for _, w in ipairs(wrap(l)) do out[#out + 1] = w end
  end
  return table.concat(out, "\n")
end

---------------------------------------------------------------- the short form

local function short(tr)
  local p, k = tr:params(), tr:terms()
  local r = p.rocker
  local F = type(p.gas_force) == "function" and "F(φ)" or (num(p.gas_force or 0) .. " N")
  local out = {
    "  J(φ) φ'' + ½ J'(φ) φ'² = Q",
    string.format("  J(φ) = A + B y'(φ)²,  A = I20 = %s kg m²", num(k.A)),
    string.format("  B = m3 + I40/l1² + m5 (l2/l1)² = %s + %s + %s = %s kg",
      num(k.B_tappet), num(k.B_rocker), num(k.B_valve), num(k.B)),
    string.format("  l2/l1 = %s / %s = %s", fmt.num(r.l2 / 1e-3, 3) .. " mm",
      fmt.num(r.l1 / 1e-3, 3) .. " mm", num(k.ratio)),
    "  Q = M2 + y'(φ) [ −G3 + (l2/l1)(G5 − c (z + b) − F) ],  z = (l2/l1) y",
    string.format("  G3 = m3 g = %s N,  G5 = m5 g = %s N,", num(k.G3), num(k.G5)),
    string.format("  c = %s N/m,  b = %s,  F = %s", num(p.spring.stiffness),
      fmt.num((p.spring.preload or 0) / 1e-3, 3) .. " mm", F),
    "  contact force N = B (y'' φ'² + y' φ'') + G3 − (l2/l1)(G5 − c (z + b) − F)",
    "    (must stay ≥ 0)",
  }
  if r.small_angle == false then
    out[3] = out[3] .. "  at zero lift"
    out[#out + 1] = "  exact rocker: I40/l1² becomes I40/(l1² cos²ψ), so B = B(y),"
    out[#out + 1] = "    ½J' = y'(B y'' + ½ B'(y) y'²), and N gains ½ B'(y) (y' φ')²"
  end
  return lines_out(out)
end

---------------------------------------------------------------- the steps

-- Each step: a title, the paper's equation numbers, and lines that are
-- prose {"p", text, tex} or mathematics {"m", text, tex}; tex is LaTeX (in
-- an align* for "m"), text what the terminal shows.
local function derivation(tr, o)
  local p, k = tr:params(), tr:terms()
  local r, s = p.rocker, p.spring
  local exact = r.small_angle == false
  local c, b = s.stiffness, s.preload or 0
  local m3, I40, m5 = p.tappet_mass or 0, r.inertia or 0, p.valve_mass or 0
  local l1, l2 = r.l1, r.l2
  local g = p.gravity or 9.81
  local gasfn = type(p.gas_force) == "function"
  local steps = {}
  local function step(title, eqs, lines) steps[#steps + 1] = {title = title, eqs = eqs, lines = lines} end

  step("Kinetic energy", "(2)-(11)", {
    {"p", "One coordinate, the cam angle φ. Every member's speed follows from the",
      "One generalized coordinate, the cam angle $\\varphi$; with $y' = dy/d\\varphi$"},
    {"p", "cam speed φ' and the profile's slope y' = dy/dφ:",
      "every member's speed follows from the cam speed $\\dot\\varphi$:"},
    {"m", "tappet  y(t) = y(φ):     dy/dt = y' φ'",
      "\\dot y &= y'(\\varphi)\\,\\dot\\varphi"},
    {"m", "rocker  l1 sin ψ = y:    ψ' = y' φ' / l1" .. (exact and "  (exact: / (l1 cos ψ))" or "  (small ψ)"),
      exact and "\\dot\\psi &= \\frac{y'\\,\\dot\\varphi}{l_1\\cos\\psi}"
        or "\\dot\\psi &= \\frac{y'\\,\\dot\\varphi}{l_1} \\quad(\\text{small }\\psi)"},
    {"m", "valve   z = (l2/l1) y:   dz/dt = (l2/l1) y' φ'",
      "\\dot z &= \\frac{l_2}{l_1}\\,y'\\,\\dot\\varphi"},
    {"m", "Ek = ½ I20 φ'² + ½ m3 (dy/dt)² + ½ I40 ψ'² + ½ m5 (dz/dt)²",
      "E_k &= \\tfrac12 I_{20}\\dot\\varphi^2 + \\tfrac12 m_3\\dot y^2 + \\tfrac12 I_{40}\\dot\\psi^2"
        .. " + \\tfrac12 m_5\\dot z^2"},
    {"m", "   = ½ φ'² (A + B y'²)",
      "&= \\tfrac12\\,\\dot\\varphi^2\\,\\bigl(A + B\\,y'^2\\bigr)"},
  })

  local bl = {
    {"m", string.format("A = I20 = %s kg m²", num(k.A)),
      string.format("A &= I_{20} = %s\\ \\mathrm{kg\\,m^2}", tnum(k.A))},
    {"m", "B = m3 + I40/l1² + m5 (l2/l1)²",
      "B &= m_3 + \\frac{I_{40}}{l_1^2} + m_5\\Bigl(\\frac{l_2}{l_1}\\Bigr)^2"},
    {"m", string.format("  = %s + %s / %s² + %s × %s²", num(m3), num(I40), num(l1), num(m5), num(k.ratio)),
      string.format("&= %s + \\frac{%s}{%s^2} + %s\\times %s^2", tnum(m3), tnum(I40), tnum(l1), tnum(m5),
        tnum(k.ratio))},
    {"m", string.format("  = %s + %s + %s = %s kg%s", num(k.B_tappet), num(k.B_rocker), num(k.B_valve),
      num(k.B), exact and " (at zero lift)" or ""),
      string.format("&= %s + %s + %s = %s\\ \\mathrm{kg}", tnum(k.B_tappet), tnum(k.B_rocker),
        tnum(k.B_valve), tnum(k.B))},
    {"p", string.format("B is the follower chain's mass reduced to the tappet; the valve is %s %%",
      fmt.num(100 * k.B_valve / k.B, 3)),
      string.format("$B$ is the follower chain's mass reduced to the tappet; the valve is %s\\,\\%%",
        fmt.num(100 * k.B_valve / k.B, 3))},
    {"p", string.format("of it (the lever ratio l2/l1 = %s counts squared).", num(k.ratio)),
      string.format("of it: the lever ratio $l_2/l_1 = %s$ counts squared.", tnum(k.ratio))},
  }
  if exact then
    bl[#bl + 1] = {"p", "Exact rocker: I40/l1² becomes I40/(l1² cos²ψ), so B = B(y) grows with lift.",
      "Exact rocker: $I_{40}/l_1^2$ becomes $I_{40}/(l_1^2\\cos^2\\psi)$, so $B = B(y)$ grows with lift."}
  end
  step("The reduced masses A and B", "(12), (13)", bl)

  step("Lagrange's equation of the second kind", "(1), (14)-(16)", {
    {"m", "d/dt (∂Ek/∂φ') − ∂Ek/∂φ = Q",
      "\\frac{d}{dt}\\frac{\\partial E_k}{\\partial\\dot\\varphi} - \\frac{\\partial E_k}{\\partial\\varphi} &= Q"},
    {"m", "∂Ek/∂φ' = φ' (A + B y'²)",
      "\\frac{\\partial E_k}{\\partial\\dot\\varphi} &= \\dot\\varphi\\,\\bigl(A + B\\,y'^2\\bigr)"},
    {"m", "d/dt ∂Ek/∂φ' = φ'' (A + B y'²) + 2 B y' y'' φ'²",
      "\\frac{d}{dt}\\frac{\\partial E_k}{\\partial\\dot\\varphi} &= \\ddot\\varphi\\,\\bigl(A + B\\,y'^2\\bigr)"
        .. " + 2B\\,y'y''\\,\\dot\\varphi^2"},
    {"m", "∂Ek/∂φ = B y' y'' φ'²",
      "\\frac{\\partial E_k}{\\partial\\varphi} &= B\\,y'y''\\,\\dot\\varphi^2"},
    {"p", "Ek depends on φ through y'(φ): that term is what makes the equation nonlinear.",
      "$E_k$ depends on $\\varphi$ through $y'(\\varphi)$: that term makes the equation nonlinear."},
  })

  local Ftext = gasfn and "F(φ) from a function" or (num(p.gas_force or 0) .. " N")
  local Ftex = gasfn and "F(\\varphi)" or (tnum(p.gas_force or 0) .. "\\ \\mathrm{N}")
  step("The generalized force from virtual work", "(17)-(22)", {
    {"p", "A virtual turn δφ moves the tappet δy = y' δφ, the valve δz = (l2/l1) y' δφ;",
      "A virtual turn $\\delta\\varphi$ moves the tappet $\\delta y = y'\\delta\\varphi$ and the valve"
        .. " $\\delta z = (l_2/l_1)\\,y'\\delta\\varphi$;"},
    {"p", "the drive torque, the weights, the spring and the gas force do the work",
      "the drive torque, the weights, the spring and the gas force do the work"},
    {"m", "Q δφ = M2 δφ − G3 δy + G5 δz − c (z + b) δz − F δz",
      "Q\\,\\delta\\varphi &= M_2\\,\\delta\\varphi - G_3\\,\\delta y + G_5\\,\\delta z - c\\,(z+b)\\,\\delta z"
        .. " - F\\,\\delta z"},
    {"m", "Q = M2 + y' [ −G3 + (l2/l1) (G5 − c (z + b) − F) ]",
      "Q &= M_2 + y'\\Bigl[-G_3 + \\frac{l_2}{l_1}\\bigl(G_5 - c\\,(z+b) - F\\bigr)\\Bigr]"},
    {"m", string.format("G3 = m3 g = %s × %s = %s N,   G5 = m5 g = %s N", num(m3), num(g), num(k.G3), num(k.G5)),
      string.format("G_3 &= m_3 g = %s\\ \\mathrm{N},\\quad G_5 = m_5 g = %s\\ \\mathrm{N}", tnum(k.G3),
        tnum(k.G5))},
    {"m", string.format("c = %s N/m,   b = %s,   F = %s,   l2/l1 = %s", num(c), mm(b), Ftext, num(k.ratio)),
      string.format("c &= %s\\ \\mathrm{N/m},\\quad b = %s\\ \\mathrm{mm},\\quad F = %s", tnum(c),
        tnum(b / 1e-3), Ftex)},
  })

  step("The equation of motion", "", {
    {"m", "(A + B y'²) φ'' + B y' y'' φ'² = Q",
      "\\bigl(A + B\\,y'^2\\bigr)\\,\\ddot\\varphi + B\\,y'y''\\,\\dot\\varphi^2 &= Q"},
    {"m", string.format("(%s + %s y'²) φ'' + %s y' y'' φ'² = Q", num(k.A), num(k.B), num(k.B)),
      string.format("\\bigl(%s + %s\\,y'^2\\bigr)\\,\\ddot\\varphi + %s\\,y'y''\\,\\dot\\varphi^2 &= Q",
        tnum(k.A), tnum(k.B), tnum(k.B))},
    {"p", "It is J(φ) φ'' + ½ J'(φ) φ'² = Q with the reduced inertia J = A + B y'², the",
      "It is $J(\\varphi)\\,\\ddot\\varphi + \\tfrac12 J'(\\varphi)\\,\\dot\\varphi^2 = Q$ with the reduced"
        .. " inertia $J = A + B\\,y'^2$,"},
    {"p", "form camdyn integrates. Given M2 it yields φ(t) (dynamic drive); given φ(t)",
      "the form camdyn integrates. Given $M_2$ it yields $\\varphi(t)$ (dynamic drive); given"
        .. " $\\varphi(t)$"},
    {"p", "it yields the torque M2 the drive must supply (kinematic drive).",
      "it yields the torque $M_2$ the drive must supply (kinematic drive)."},
  })

  -- one instant, by hand
  local phi, w, al = o.phi or 120 * units.deg, o.speed or 3000 * units.rpm, o.alpha or 0
  local y, y1, y2 = tr:cam():eval(phi)
  -- round-off as 0 (fmt.clean), against each derivative's largest value
  -- over the turn: at 90 deg an eccentric cam's y'' is e cos(pi/2) = 3e-19 m
  local sc = {0, 0, 0}
  for i = 0, 359 do
    local v = table.pack(tr:cam():eval(i * 2 * math.pi / 360))
    for j = 1, 3 do if v[j] == v[j] then sc[j] = math.max(sc[j], math.abs(v[j])) end end
  end
  y, y1, y2 = fmt.clean(y, sc[1]), fmt.clean(y1, sc[2]), fmt.clean(y2, sc[3])
  local st = tr:state(phi, w, al)
  local F = tr:gas_force(phi)
  local z = k.ratio * y
  local Bh = k.B
  if exact then Bh = k.B_tappet + k.B_valve + k.B_rocker / (1 - (y / l1) ^ 2) end
  local ydd = fmt.clean(y2 * w * w + y1 * al, sc[3] * w * w + sc[2] * math.abs(al))
  local load = k.G3 - k.ratio * (k.G5 - c * (z + b) - F)
  local N = Bh * ydd + load
  local extra = 0
  if exact then
    local cos2 = 1 - (y / l1) ^ 2
    local dB = 2 * I40 * y / (l1 ^ 4 * cos2 * cos2)
    extra = 0.5 * dB * (y1 * w) ^ 2
    N = N + extra
  end
  local M2 = k.A * al + y1 * N
  local inst = {
    {"m", "B ÿ = N − G3 + (l2/l1) (G5 − c (z + b) − F),   ÿ = y'' φ'² + y' φ''",
      "B\\,\\ddot y &= N - G_3 + \\frac{l_2}{l_1}\\bigl(G_5 - c\\,(z+b) - F\\bigr),\\quad"
        .. " \\ddot y = y''\\dot\\varphi^2 + y'\\ddot\\varphi"},
    {"m", "N = B (y'' φ'² + y' φ'') + G3 − (l2/l1) (G5 − c (z + b) − F)   ≥ 0",
      "N &= B\\,\\bigl(y''\\dot\\varphi^2 + y'\\ddot\\varphi\\bigr) + G_3"
        .. " - \\frac{l_2}{l_1}\\bigl(G_5 - c\\,(z+b) - F\\bigr) \\;\\ge\\; 0"},
    {"p", "N must stay ≥ 0 for the contact to hold; then M2 = A φ'' + y' N.",
      "$N$ must stay $\\ge 0$ for the contact to hold; then $M_2 = A\\,\\ddot\\varphi + y'N$."},
    {"p", string.format("At φ = %s°, φ' = %s rpm = %s rad/s, φ'' = %s rad/s²:", num(phi / units.deg),
      num(w / units.rpm), num(w), num(al)),
      string.format("At $\\varphi = %s^\\circ$, $\\dot\\varphi = %s$ rpm $= %s$ rad/s,"
        .. " $\\ddot\\varphi = %s$ rad/s$^2$:", tnum(phi / units.deg), tnum(w / units.rpm), tnum(w), tnum(al))},
    {"m", string.format("y = %s,  y' = %s mm/rad,  y'' = %s mm/rad²,  z = %s", mm(y), num(y1 / 1e-3),
      num(y2 / 1e-3), mm(z)),
      string.format("y &= %s\\ \\mathrm{mm},\\quad y' = %s\\ \\mathrm{mm/rad},\\quad y'' = %s\\ \\mathrm{mm/rad^2}",
        tnum(y / 1e-3), tnum(y1 / 1e-3), tnum(y2 / 1e-3))},
    {"m", string.format("ÿ = %s × %s² + %s × %s = %s m/s²", fac(y2), num(w), fac(y1), fac(al), num(ydd)),
      string.format("\\ddot y &= %s\\times %s^2 + %s\\times %s = %s\\ \\mathrm{m/s^2}", tfac(y2), tnum(w),
        tfac(y1), tfac(al), tnum(ydd))},
    {"m", string.format("c (z + b) = %s × %s = %s N", num(c), num(z + b), num(c * (z + b))),
      string.format("c\\,(z+b) &= %s\\times %s = %s\\ \\mathrm{N}", tnum(c), tnum(z + b), tnum(c * (z + b)))},
    {"m", string.format("N = %s × %s + %s − %s × (%s − %s − %s)", num(Bh), fac(ydd), num(k.G3), num(k.ratio),
      num(k.G5), num(c * (z + b)), fac(F)),
      string.format("N &= %s\\times %s + %s - %s\\times(%s - %s - %s)", tnum(Bh), tfac(ydd), tnum(k.G3),
        tnum(k.ratio), tnum(k.G5), tnum(c * (z + b)), tfac(F))},
  }
  if exact then
    inst[#inst + 1] = {"m", string.format("  + ½ B'(y) (y' φ')² = %s N  (exact rocker, B(y) = %s kg)",
      num(extra), num(Bh)),
      string.format("&\\quad + \\tfrac12 B'(y)\\,(y'\\dot\\varphi)^2 = %s\\ \\mathrm{N}", tnum(extra))}
  end
  inst[#inst + 1] = {"m", string.format("  = %s N      M2 = %s × %s + %s × %s = %s N m", num(N), num(k.A), fac(al),
    fac(y1), fac(N), num(M2)),
    string.format("&= %s\\ \\mathrm{N},\\qquad M_2 = %s\\ \\mathrm{N\\,m}", tnum(N), tnum(M2))}
  inst[#inst + 1] = {"p", string.format("(train:state(%s*deg, %s*rpm%s) agrees: N = %s N, M2 = %s N m)",
    num(phi / units.deg), num(w / units.rpm), al ~= 0 and (", " .. num(al)) or "", num(st["contact.force"]),
    num(st["cam.torque"])),
    string.format("(camdyn's \\texttt{train:state} agrees: $N = %s$ N, $M_2 = %s$ N\\,m.)",
      tnum(st["contact.force"]), tnum(st["cam.torque"]))}
  step("The contact force, and one instant by hand", "", inst)
  return steps, {N = N, M2 = M2, ydd = ydd}
end

-- The text of the steps (or step `only`); with chunks, also each step's own
-- text (the first with the introduction), for the pager.
local function render_text(steps, only, chunks)
  local out = {"The paper's derivation with this train's numbers.  φ', φ'': the cam's speed",
    "and acceleration (d/dt); y', y'': dy/dφ, d²y/dφ² of the profile y(φ)."}
  if only then out = {} end
  local from = 1
  for i, st in ipairs(steps) do
    if only and i ~= only then goto continue end
    if chunks and i > 1 and not only then
      chunks[#chunks + 1] = lines_out({table.unpack(out, from)})
      from = #out + 1
    end
    if #out > 0 then out[#out + 1] = "" end
    out[#out + 1] = string.format("Step %d of %d: %s%s", i, #steps, st.title,
      st.eqs ~= "" and ("   paper eqs. " .. st.eqs) or "")
    for _, l in ipairs(st.lines) do
      out[#out + 1] = (l[1] == "m" and "    " or "  ") .. l[2]
    end
    ::continue::
  end
  if chunks then chunks[#chunks + 1] = lines_out({table.unpack(out, from)}) end
  return lines_out(out)
end

local function render_latex(steps, only)
  local out = {"% camdyn train:explain{steps = true, format = \"latex\"}: one beamer frame a step;",
    "% \\input this file in a beamer document (packages: amsmath).", ""}
  for i, st in ipairs(steps) do
    if only and i ~= only then goto continue end
    out[#out + 1] = string.format("\\begin{frame}{%d. %s}", i, st.title)
    if st.eqs ~= "" then out[#out + 1] = "\\framesubtitle{paper, eqs.~" .. st.eqs:gsub("%-", "--") .. "}" end
    local in_math = false
    for j, l in ipairs(st.lines) do
      if l[1] == "m" then
        if not in_math then out[#out + 1] = "\\begin{align*}" in_math = true end
        local nxt = st.lines[j + 1]
        out[#out + 1] = "  " .. l[3] .. ((nxt and nxt[1] == "m") and " \\\\" or "")
      else
        if in_math then out[#out + 1] = "\\end{align*}" in_math = false end
        out[#out + 1] = l[3]
      end
    end
    if in_math then out[#out + 1] = "\\end{align*}" end
    out[#out + 1] = "\\end{frame}"
    out[#out + 1] = ""
    ::continue::
  end
  return table.concat(out, "\n")
end

local allowed = {text = true, steps = true, step = true, format = true, phi = true, speed = true, alpha = true,
  file = true}

-- train:explain() prints the short form; {text = true} returns it;
-- {steps = true [, phi, speed, alpha]} the derivation, {step = k} its k-th
-- step alone; format = "latex" the
-- same as beamer frames; file = "derivation.tex" writes it.
function M.explain(tr, opts)
  if opts ~= nil and type(opts) ~= "table" then
    error("train:explain: options must be a table such as {steps = true} (got " .. type(opts) .. ")", 2)
  end
  opts = opts or {}
  for key in pairs(opts) do
    if not allowed[key] then
      error("train:explain: unknown option '" .. tostring(key)
        .. "' (allowed: alpha, file, format, phi, speed, step, steps, text)", 2)
    end
  end
  local format = opts.format or "text"
  if format ~= "text" and format ~= "latex" then
    error("train:explain: format must be \"text\" or \"latex\" (got " .. tostring(opts.format) .. ")", 2)
  end
  for _, key in ipairs{"phi", "speed", "alpha"} do
    local v = opts[key]
    if v ~= nil and (type(v) ~= "number" or v ~= v or math.abs(v) == math.huge) then
      error(string.format("train:explain: %s must be a finite number (got %s)", key, tostring(v)), 2)
    end
  end
  if opts.speed ~= nil and not (opts.speed > 0) then
    error("train:explain: speed must be > 0, rad/s (got " .. tostring(opts.speed) .. ")", 2)
  end
  -- the hand computation must stay a number: at 1e160 rad/s the inertia
  -- force overflowed to N = -inf, and train:state "agreed"
  if opts.speed ~= nil and opts.speed > 1e6 then
    error("train:explain: speed must be at most 1e6 rad/s, about ten million rpm (got " .. tostring(opts.speed)
      .. "): beyond it the inertia forces of the worked instant are no longer numbers one can check by hand", 2)
  end
  if opts.alpha ~= nil and math.abs(opts.alpha) > 1e12 then
    error("train:explain: alpha must be within +-1e12 rad/s² (got " .. tostring(opts.alpha) .. ")", 2)
  end
  local only = opts.step
  if only ~= nil and (math.type(only) == nil or only ~= math.floor(only) or only < 1 or only > 6) then
    error("train:explain: step must be a whole number from 1 to 6 (got " .. tostring(only) .. ")", 2)
  end
  only = only and math.tointeger(only)
  if opts.file ~= nil and type(opts.file) ~= "string" then
    error("train:explain: file must be a path (got " .. type(opts.file) .. ")", 2)
  end
  local text, steps
  local chunks = {}
  if opts.steps or only or format == "latex" or opts.phi or opts.speed or opts.alpha then
    steps = derivation(tr, opts)
    text = format == "latex" and render_latex(steps, only) or render_text(steps, only, chunks)
  else
    text = short(tr)
  end
  if opts.file then
    require("camdyn.plot").write_atomic(opts.file, text .. "\n", "train:explain")
    return opts.file
  end
  if opts.text then return text end
  -- at the REPL, on a terminal: the derivation one step at a time
  local repl = require("camdyn.repl")
  if steps and format == "text" and not only and repl.interactive() then
    return repl.page(text, chunks, function(i)
      return string.format("step %d of %d: %s", i, #steps, steps[i].title)
    end)
  end
  print(text)
end

M.derivation = derivation
return M
