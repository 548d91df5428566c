-- :LfcExplore [args]: runs `lfc explore FILE --format json [args]` on the current buffer's file
-- in the background (vim.fn.jobstart, so the editor stays responsive), puts each violation
-- (type E) and each piece of dead logic (type W) into the quickfix list at its position, opens
-- the list when it is not empty and notifies the summary. When lfc cannot run the search (exit
-- 2, or output that is not JSON lines) the message says why, with stderr.
-- The JSON-lines schema is in crates/lf-run/README.md ("lfc explore --format json").
--
--   :LfcExplore --world tests/world.toml
--   :LfcExplore --machine grip --world world.toml --write-tests .lfc/explore
local M = {}

local function is_absolute(path)
  return path:sub(1, 1) == "/" or path:match("^%a:[/\\]") ~= nil
end

--- A JSON value, nil for JSON null (vim.fn.json_decode gives vim.NIL for it).
local function value(v)
  if v == vim.NIL then return nil end
  return v
end

--- Reads the output lines; returns the decoded objects, or nil and the first line that is not one.
function M.decode(lines)
  local objects = {}
  for number, line in ipairs(lines) do
    if line:match("%S") then
      local ok, object = pcall(vim.fn.json_decode, line)
      if not ok or type(object) ~= "table" or object.kind == nil then
        return nil, { line = number, text = line }
      end
      table.insert(objects, object)
    end
  end
  return objects
end

local function plural(n, word)
  return ("%d %s%s"):format(n, word, n == 1 and "" or "s")
end

--- A choice of a violation's `choices`, as a short phrase.
local function describe_choice(choice)
  local chosen = type(choice.chosen) == "table" and choice.chosen or {}
  if choice.point == "call" then
    return ("%s.%s call %s: %s"):format(tostring(choice.service), tostring(choice.operation), tostring(choice.call),
      tostring(value(chosen.status)))
  elseif choice.point == "stub" then
    return ("%s ends through %s"):format(tostring(choice.state), tostring(value(chosen.port)))
  end
  return tostring(value(choice.point) or "choice")
end

--- The quickfix items of the decoded objects: violations (E) and dead logic (W); files relative
--- to `cwd`, findings without a position on line 1 of `file`.
function M.items(objects, cwd, file)
  local items = {}
  local complete = true
  for _, object in ipairs(objects) do
    if object.kind == "end" and object.complete == false then complete = false end
  end
  local function at(object)
    local path = value(object.file)
    if type(path) ~= "string" then path = file elseif not is_absolute(path) then path = cwd .. "/" .. path end
    return path, tonumber(value(object.line)) or 1, tonumber(value(object.column)) or 1
  end
  for _, object in ipairs(objects) do
    if object.kind == "violation" then
      local path, lnum, col = at(object)
      local kind = tostring(value(object.violation) or "violation")
      local state = value(object.state)
      local choices = {}
      for _, choice in ipairs(type(object.choices) == "table" and object.choices or {}) do
        table.insert(choices, describe_choice(choice))
      end
      local how = #choices == 0 and "in the world as written" or ("after " .. table.concat(choices, "; "))
      local text = ("%s%s: %s (%s)"):format(kind, state and (" in `" .. state .. "`") or "", tostring(value(object.message) or ""), how)
      local test = value(object.test_file)
      if type(test) == "string" then text = text .. " [test: " .. test .. "]" end
      table.insert(items, { filename = path, lnum = lnum, col = col, type = "E", text = text })
    elseif object.kind == "dead" then
      local path, lnum, col = at(object)
      local port = value(object.port)
      local what = port and ("port `%s` of `%s` is never taken"):format(port, tostring(object.state))
        or ("state `%s` is never activated"):format(tostring(object.state))
      local bound = complete and "in any explored run" or "in the runs explored before the search stopped"
      table.insert(items, { filename = path, lnum = lnum, col = col, type = "W", text = "dead logic: " .. what .. " " .. bound })
    end
  end
  return items
end

local function first_line(lines)
  for _, line in ipairs(lines or {}) do
    if line:match("%S") then return vim.trim(line) end
  end
  return "no message on stderr"
end

--- The summary and its level for the exit code, the decoded objects and stderr (exit 0 clean,
--- 1 violations, 3 budget out, 2 usage and I/O).
function M.summary(name, code, objects, stderr, malformed)
  local levels = vim.log.levels
  local errors = table.concat(stderr or {}, "\n")
  if malformed ~= nil then
    return ("lfc explore %s: line %d of its output is not a JSON object: %s\n%s"):format(name, malformed.line, malformed.text, errors), levels.ERROR
  end
  local finish
  local violations, dead = 0, 0
  for _, object in ipairs(objects) do
    if object.kind == "end" then finish = object end
    if object.kind == "violation" then violations = violations + 1 end
    if object.kind == "dead" then dead = dead + 1 end
  end
  if finish == nil or (code ~= 0 and code ~= 1 and code ~= 3) then
    if code == 1 then
      return ("lfc explore %s: the checks refuse the search: %s\n%s"):format(name, first_line(stderr), errors), levels.ERROR
    end
    return ("lfc explore %s failed (exit %s): %s\n%s"):format(name, tostring(code), first_line(stderr), errors), levels.ERROR
  end
  local covered = plural(tonumber(finish.runs) or 0, "run") .. ", " .. plural(tonumber(finish.states) or 0, "state")
    .. (dead > 0 and (", " .. dead .. " dead") or "")
  local machine = tostring(value(finish.machine) or name)
  if violations > 0 then
    return ("lfc explore %s: %s (%s)"):format(machine, plural(violations, "violation"), covered), levels.WARN
  end
  if code == 3 or finish.complete == false then
    return ("lfc explore %s: no violations so far, but the budget ran out (%s) after %s"):format(machine,
      tostring(value(finish.incomplete) or "incomplete"), covered), levels.WARN
  end
  return ("lfc explore %s: no violations (%s)"):format(machine, covered), levels.INFO
end

--- Explores `file` with the extra arguments `args` (a list); calls `done(result)` when it ends
--- with { code, items, message, level }. Returns the job id, or nil when lfc is missing.
function M.run(file, args, done)
  local lfc = require("lfc")
  local binary = lfc.binary()
  if binary == nil then return nil end
  local cwd = vim.fn.getcwd()
  local command = { binary, "explore", file, "--format", "json" }
  vim.list_extend(command, args or {})
  local stdout, stderr = {}, {}
  local options = {
    cwd = cwd,
    stdout_buffered = true,
    stderr_buffered = true,
    on_stdout = function(_, data) stdout = data or {} end,
    on_stderr = function(_, data) stderr = data or {} end,
    on_exit = function(_, code)
      local name = vim.fn.fnamemodify(file, ":t")
      local objects, malformed = M.decode(stdout)
      local items = objects and M.items(objects, cwd, file) or {}
      local message, level = M.summary(name, code, objects or {}, stderr, malformed)
      local result = { code = code, items = items, message = message, level = level }
      M.last = result
      if objects ~= nil and level ~= vim.log.levels.ERROR then
        vim.fn.setqflist({}, " ", { title = "lfc explore " .. name, items = items })
        if #items > 0 then vim.cmd("copen") end
      end
      vim.notify(message, level)
      if done ~= nil then done(result) end
    end,
  }
  local env = lfc.cmd_env()
  if env ~= nil then options.env = env end
  local job = vim.fn.jobstart(command, options)
  if job <= 0 then
    vim.notify("lfc: could not start `" .. binary .. " explore` (jobstart returned " .. job .. ")", vim.log.levels.ERROR)
    return nil
  end
  return job
end

--- :LfcExplore [args]
function M.command(options)
  local file = vim.api.nvim_buf_get_name(0)
  if file == "" or vim.bo.filetype ~= "lf" then
    vim.notify("lfc: :LfcExplore needs a Lingua Franka (.lf) buffer with a file", vim.log.levels.ERROR)
    return
  end
  vim.notify("lfc explore " .. vim.fn.fnamemodify(file, ":t") .. ": searching…", vim.log.levels.INFO)
  M.run(vim.fn.fnamemodify(file, ":p"), options.fargs)
end

function M.setup_command()
  vim.api.nvim_create_user_command("LfcExplore", M.command, {
    nargs = "*",
    complete = "file",
    desc = "lfc: explore the current state machine (lfc explore) into the quickfix list",
  })
end

return M
