-- camdyn.pretty: readable, cycle-safe, width-aware rendering of Lua values,
-- used by the REPL's auto-print. Never calls user code except __tostring.
local M = {}

local keywords = {}
for w in ([[and break do else elseif end false for function goto if in
  local nil not or repeat return then true until while]]):gmatch("%a+") do keywords[w] = true end

local function is_ident(k)
  return type(k) == "string" and k:match("^[%a_][%w_]*$") and not keywords[k]
end

local function scalar(v)
  local t = type(v)
  if t == "string" then return string.format("%q", v):gsub("\\\n", "\\n") end
  if t == "number" then
    if math.type(v) == "integer" then return tostring(v) end
    if v ~= v then return "nan" end
    if v == math.huge then return "inf" elseif v == -math.huge then return "-inf" end
    return string.format("%.14g", v)
  end
  if t == "table" then
    local mt = debug.getmetatable(v)
    if mt and rawget(mt, "__tostring") then
      local ok, s = pcall(tostring, v)
      if ok then return s end
    end
    return nil
  end
  local ok, s = pcall(tostring, v)
  return ok and s or ("<" .. t .. ">")
end

local function sorted_keys(t)
  local n = #t
  local keys = {}
  for k in next, t do
    if not (math.type(k) == "integer" and k >= 1 and k <= n) then keys[#keys + 1] = k end
  end
  table.sort(keys, function(a, b)
    local ta, tb = type(a), type(b)
    if ta ~= tb then return ta < tb end
    if ta == "number" or ta == "string" then return a < b end
    return tostring(a) < tostring(b)
  end)
  return n, keys
end

-- Renders v; tables go on one line when they fit in `width`, else one
-- entry per line. `seen` breaks cycles.
local function render(v, indent, width, seen, depth)
  local s = scalar(v)
  if s then return s end
  if seen[v] then return "<cycle>" end
  if depth > 8 then return "{...}" end
  seen[v] = true
  local n, keys = sorted_keys(v)
  local parts = {}
  local limit = 200
  for i = 1, math.min(n, limit) do
    parts[#parts + 1] = render(v[i], indent .. "  ", width, seen, depth + 1)
  end
  if n > limit then parts[#parts + 1] = string.format("... (%d more)", n - limit) end
  for i, k in ipairs(keys) do
    if i > limit then parts[#parts + 1] = string.format("... (%d more keys)", #keys - limit) break end
    local ks = is_ident(k) and k or ("[" .. (scalar(k) or tostring(k)) .. "]")
    parts[#parts + 1] = ks .. " = " .. render(v[k], indent .. "  ", width, seen, depth + 1)
  end
  seen[v] = nil
  if #parts == 0 then return "{}" end
  local one = "{" .. table.concat(parts, ", ") .. "}"
  if #one + #indent <= width and not one:find("\n") then return one end
  return "{\n" .. indent .. "  " .. table.concat(parts, ",\n" .. indent .. "  ") .. "\n" .. indent .. "}"
end

function M.render(v, width)
  return render(v, "", width or 80, {}, 0)
end

return M
