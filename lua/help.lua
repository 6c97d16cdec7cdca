-- camdyn.help: help() texts, read from the docs/ pages embedded in the
-- binary, so the REPL and docs/ can never drift apart.
local camdyn, internal = ...
local M = {}

local sections, order = nil, {}

-- The key of a heading: the code in backticks up to its argument list,
-- e.g. "### `cam:eval(phi)`" -> "cam:eval".
local function heading_key(text)
  local code = text:match("`([^`]+)`")
  if not code then return nil end
  return (code:match("^([^%s({]+)"))
end

local function parse()
  if sections then return sections end
  sections = {}
  local names = {}
  for name in pairs(internal.docs) do names[#names + 1] = name end
  table.sort(names)
  for _, name in ipairs(names) do
    local lines = {}
    for line in (internal.docs[name] .. "\n"):gmatch("(.-)\n") do lines[#lines + 1] = line end
    local i = 1
    local in_code = false
    local heads = {}
    for n, line in ipairs(lines) do
      if line:match("^```") then in_code = not in_code end
      if not in_code then
        local hashes, text = line:match("^(#+)%s+(.*)$")
        if hashes then heads[#heads + 1] = {n = n, level = #hashes, text = text} end
      end
    end
    for k, h in ipairs(heads) do
      local stop = #lines
      for j = k + 1, #heads do
        if heads[j].level <= h.level then stop = heads[j].n - 1 break end
      end
      local key = heading_key(h.text)
      if key and not sections[key] then
        sections[key] = table.concat(lines, "\n", h.n, stop):gsub("%s+$", "")
        order[#order + 1] = key
      end
    end
    i = i + 1
  end
  return sections
end

-- Function values -> documented names, by walking camdyn and its types.
local function name_of(fn)
  for k, v in pairs(camdyn) do
    if v == fn then return "camdyn." .. k end
    if type(v) == "table" and k:sub(1, 1) ~= "_" then
      for k2, v2 in pairs(v) do
        if v2 == fn then return "camdyn." .. k .. "." .. k2 end
      end
    end
  end
  local prefixes = {Law = "law", Cam = "cam", Train = "train", History = "h", Series = "series", SweepResult = "res", Compliant = "ct"}
  for tname, mt in pairs(internal.types) do
    local methods = type(mt.__index) == "table" and mt.__index or mt.methods
    for k, v in pairs(methods or {}) do
      if v == fn then return prefixes[tname] .. ":" .. k end
    end
  end
  return nil
end

local function type_key(x)
  local mt = getmetatable(x)
  local prefixes = {Law = "law", Cam = "cam", Train = "train", History = "h", Series = "series", SweepResult = "res", Compliant = "ct"}
  for tname, m in pairs(internal.types) do
    if m == mt then return prefixes[tname] end
  end
  if type(x) == "table" then
    for k, v in pairs(camdyn) do
      if v == x and type(k) == "string" and k:sub(1, 1) ~= "_" then return "camdyn." .. k end
    end
  end
  return nil
end

-- An object's introduction where its type has no section of its own: a law
-- is introduced by its constructor.
local intro_of = {law = "camdyn.law"}

-- Markdown for a terminal: drop the code fences and backticks.
local function plain(text)
  local out = text:gsub("\n?```[%w]*\n", "\n"):gsub("`", "")
  return out
end

function M.text(x)
  local s = parse()
  if x == nil then
    return plain(internal.docs["guide.md"] or "camdyn: no guide found")
  end
  local key
  if type(x) == "string" then
    key = x:gsub("%(.*$", "")
    if x == camdyn then key = "camdyn" end
  elseif x == camdyn then
    key = "camdyn"
  elseif type(x) == "function" then
    key = name_of(x)
  else
    key = type_key(x)
  end
  local ikey = key and (s[key] and key or intro_of[key])
  if ikey and s[ikey] and type(x) ~= "string" and type(x) ~= "function" and x ~= camdyn
      and not tostring(key):find("^camdyn%.") then
    -- an object: its type's introduction and the list of its methods
    local text = s[ikey]
    local intro = text:match("^(.-)\n###") or text
    local methods = {}
    for _, k in ipairs(order) do
      if k:sub(1, #key + 1) == key .. ":" then methods[#methods + 1] = k end
    end
    local out = plain(intro):gsub("%s+$", "")
    if #methods > 0 then
      out = out .. "\n\nMethods: " .. table.concat(methods, ", ") ..
        "\nhelp(\"" .. methods[1] .. "\") shows one."
    end
    return out
  end
  if key and s[key] then return plain(s[key]) end
  if type(x) == "string" then
    local hits = {}
    for _, k in ipairs(order) do
      if k:find(x, 1, true) then hits[#hits + 1] = k end
    end
    if #hits == 1 then return plain(s[hits[1]]) end
    if #hits > 1 then return "help: several entries match '" .. x .. "': " .. table.concat(hits, ", ") end
    -- no heading names it: the sections whose text mentions it
    local lx = x:lower()
    for _, k in ipairs(order) do
      local body = s[k]:match("^(.-)\n###") or s[k]   -- a chapter: its introduction only
      if k ~= "camdyn.help" and body:lower():find(lx, 1, true) then hits[#hits + 1] = k end
    end
    if #hits == 1 then return plain(s[hits[1]]) end
    if #hits > 1 then
      local shown = {}
      for j = 1, math.min(#hits, 12) do shown[j] = hits[j] end
      return "help: '" .. x .. "' is mentioned in " .. table.concat(shown, ", ") ..
        (#hits > 12 and string.format(" (and %d more)", #hits - 12) or "") ..
        "\nhelp(\"" .. hits[1] .. "\") shows one."
    end
  end
  return "help: nothing documented for " .. (key or tostring(x)) .. ". Try help() for the guide or help(\"keyword\")."
end

function M.keys()
  parse()
  return order
end

-- help(x) prints the text; at the REPL, on a terminal, a screen at a time,
-- its lines broken between words at the terminal's width.
function M.help(x)
  local text = M.text(x)
  local repl = require("camdyn.repl")
  if repl.interactive() then return repl.page(text) end
  print(text)
end

camdyn.help = M.help
internal.help = M

return M
