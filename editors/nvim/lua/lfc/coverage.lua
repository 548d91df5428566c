-- :LfcCoverage [FILE]: what the tests never reached, from a coverage.json of
-- `lfc test --coverage json` (the book's reference/coverage.md and coverage.schema.json). With FILE,
-- reads it; without, runs `lfc test ROOT --coverage=json` in the current buffer's workspace
-- root first. Puts every item never reached in the quickfix list (one line each, as
-- `lfc test` lists them) and places signs in the .lf buffers: `✗` on a line with something
-- never reached, `▎` on a line whose items were all reached.
local M = {}

local uv = vim.uv or vim.loop
local group = "lfc_coverage"

local function define_signs()
  if vim.fn.hlexists("LfcCoverageNever") == 0 then
    vim.cmd("highlight default link LfcCoverageNever DiagnosticError")
    vim.cmd("highlight default link LfcCoverageCovered DiffAdd")
  end
  vim.fn.sign_define("LfcCoverageNever", { text = "✗", texthl = "LfcCoverageNever" })
  vim.fn.sign_define("LfcCoverageCovered", { text = "▎", texthl = "LfcCoverageCovered" })
end

--- The state as messages name it: its path below the machine's root.
local function state_name(path)
  return path:match("^[^.]+%.(.+)$") or path
end

--- `action#2` → `action #2`.
local function part_name(part)
  return (part or ""):gsub("#", " #")
end

--- An unreached item's sentence, as `lfc test` writes it.
function M.describe(item)
  local state = state_name(item.state)
  local kind = item.kind
  if kind == "state" then return "state " .. state .. " never activated" end
  if kind == "port" then return ("port %s of %s never taken"):format(item.port, state) end
  if kind == "condition" then
    local of = item.port and ("port " .. item.port) or part_name(item.part)
    return ("the condition of %s of %s never %s"):format(of, state, item.outcome and "true" or "false")
  end
  if kind == "script" then return ("%s of %s never run"):format(part_name(item.part), state) end
  if kind == "where" then return ("the `where` of %s never evaluated"):format(state) end
  if kind == "line" then
    return ("Lua line %d of %s of %s never run"):format(item.lua_line, part_name(item.part), state)
  end
  return kind .. " of " .. state .. " never reached"
end

--- The absolute path of a report's `file`: relative to `base` (where the tests ran), else to
--- the report's folder.
local function resolve(name, base, report_dir)
  if name:sub(1, 1) == "/" then return name end
  for _, dir in ipairs({ base, report_dir }) do
    local path = vim.fn.fnamemodify(dir .. "/" .. name, ":p")
    if uv.fs_stat(path) then return path end
  end
  return vim.fn.fnamemodify(base .. "/" .. name, ":p")
end

--- Reads a coverage.json whose relative paths are from `base`: { files = { [absolute path] =
--- { [line] = "never"|"covered" } }, never = { quickfix entries } }, or nil and a message.
function M.read(path, base)
  local handle = io.open(path, "r")
  if handle == nil then return nil, "cannot read " .. path end
  local text = handle:read("*a")
  handle:close()
  local ok, document = pcall(vim.fn.json_decode, text)
  if not ok or type(document) ~= "table" or document.version ~= 1 or type(document.files) ~= "table" then
    return nil, path .. " is not a coverage.json of `lfc test --coverage json`"
  end
  local report_dir = vim.fn.fnamemodify(path, ":p:h")
  local result = { files = {}, never = {} }
  for _, file in ipairs(document.files) do
    -- Compiled machines (file = null) have no lines to mark.
    if type(file.file) == "string" then
      local absolute = resolve(file.file, base, report_dir)
      local lines = result.files[absolute] or {}
      result.files[absolute] = lines
      for _, item in ipairs(file.items or {}) do
        if item.count == 0 then
          lines[item.line] = "never"
          table.insert(result.never, {
            filename = absolute,
            lnum = item.line,
            col = item.column,
            text = M.describe(item),
            type = "W",
          })
        elseif lines[item.line] == nil then
          lines[item.line] = "covered"
        end
      end
    end
  end
  return result
end

local last

--- Places the signs of the last report in `bufnr` (when it is one of the report's files).
function M.place(bufnr)
  if last == nil then return 0 end
  local name = vim.fn.fnamemodify(vim.api.nvim_buf_get_name(bufnr), ":p")
  local lines = last.files[name]
  vim.fn.sign_unplace(group, { buffer = bufnr })
  if lines == nil then return 0 end
  local placed = 0
  for line, mark in pairs(lines) do
    local sign = mark == "never" and "LfcCoverageNever" or "LfcCoverageCovered"
    vim.fn.sign_place(0, group, sign, bufnr, { lnum = line, priority = 5 })
    placed = placed + 1
  end
  return placed
end

--- Runs the tests of `root` with coverage into a temporary file; returns its path, or nil and
--- the output.
local function run_tests(root)
  local binary = require("lfc").binary()
  if binary == nil then return nil, "lfc not found" end
  local out = vim.fn.tempname() .. ".json"
  local command = { binary, "test", root, "--coverage=json", "--coverage-out", out }
  local output = vim.fn.system(command)
  -- 1: a test failed; the report is written all the same.
  if (vim.v.shell_error ~= 0 and vim.v.shell_error ~= 1) or not uv.fs_stat(out) then
    return nil, "`lfc test` failed:\n" .. output
  end
  return out
end

--- :LfcCoverage [FILE]. Returns the number of items never reached, or nil on an error.
function M.show(file)
  define_signs()
  local path = file
  if path == nil or path == "" then
    local message
    path, message = run_tests(require("lfc").root_dir(vim.api.nvim_buf_get_name(0)))
    if path == nil then
      vim.notify("lfc: " .. message, vim.log.levels.ERROR)
      return nil
    end
  else
    path = vim.fn.fnamemodify(vim.fn.expand(path), ":p")
  end
  -- lfc writes paths relative to the folder it ran in (Neovim's, for a run from here).
  local report, message = M.read(path, uv.cwd())
  if report == nil then
    vim.notify("lfc: " .. message, vim.log.levels.ERROR)
    return nil
  end
  last = report
  for _, bufnr in ipairs(vim.api.nvim_list_bufs()) do
    if vim.api.nvim_buf_is_loaded(bufnr) then M.place(bufnr) end
  end
  vim.fn.setqflist({}, " ", { title = "lfc coverage: never reached", items = report.never })
  vim.notify(("lfc: %d item(s) never reached"):format(#report.never))
  return #report.never
end

function M.setup()
  vim.api.nvim_create_user_command("LfcCoverage", function(options)
    M.show(options.args)
  end, {
    nargs = "?",
    complete = "file",
    desc = "lfc: what the tests never reached (coverage.json, else run lfc test) in the quickfix list and signs",
  })
  local augroup = vim.api.nvim_create_augroup("lfc_coverage", { clear = true })
  vim.api.nvim_create_autocmd("BufReadPost", {
    group = augroup,
    pattern = "*.lf",
    callback = function(event) M.place(event.buf) end,
    desc = "lfc: coverage signs of the last :LfcCoverage",
  })
end

return M
