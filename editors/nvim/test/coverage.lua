-- Headless Neovim test of :LfcCoverage, run by editors/test.sh after run.lua, as
--   nvim --headless --clean --cmd "set rtp^=editors/nvim" -c "luafile editors/nvim/test/coverage.lua"
-- with `lfc` on PATH. On a copy of the repository's examples (a workspace of its own): the
-- command runs the tests itself, then reads a report written with one test left out. Prints one
-- line per check and "N passed, N failed"; exits non-zero on failure.
local here = vim.fn.fnamemodify(debug.getinfo(1, "S").source:sub(2), ":p:h")
local examples = vim.fn.fnamemodify(here .. "/../../../examples", ":p"):gsub("/$", "")

local tap = dofile(here .. "/tap.lua")
local out, check, finish = tap.out, tap.check, tap.finish

--- The name of the coverage sign on `line` of `bufnr`, or nil.
local function sign_at(bufnr, line)
  local placed = vim.fn.sign_getplaced(bufnr, { group = "lfc_coverage", lnum = line })
  local signs = placed[1] and placed[1].signs or {}
  return signs[1] and signs[1].name
end

local ok, err = pcall(function()
  out("# Neovim " .. tostring(vim.version().major) .. "." .. tostring(vim.version().minor) .. " :LfcCoverage")
  check(":LfcCoverage exists", vim.fn.exists(":LfcCoverage") == 2)

  local workspace = vim.fn.tempname()
  vim.fn.mkdir(workspace, "p")
  vim.fn.system({ "cp", "-r", examples .. "/motion_lib", examples .. "/pick_and_place", workspace })
  io.open(workspace .. "/lfc.toml", "w"):close()
  vim.cmd("cd " .. vim.fn.fnameescape(workspace))

  -- Without FILE: the workspace's tests run; one condition outcome is never reached.
  local wait_time = workspace .. "/motion_lib/sources/wait_time.lf"
  vim.cmd("edit " .. vim.fn.fnameescape(wait_time))
  local bufnr = vim.api.nvim_get_current_buf()
  local never = require("lfc.coverage").show()
  local list = vim.fn.getqflist()
  check("the tests ran and one item was never reached", never == 1 and #list == 1, vim.inspect(list))
  local first = list[1] or {}
  check("…in the quickfix list at its position", vim.api.nvim_buf_get_name(first.bufnr or 0) == wait_time
    and first.lnum == 21 and first.col == 10, vim.inspect(first))
  check("…with lfc test's sentence", first.text == "the condition of action #1 of wait_time never false", first.text)
  check("a never sign on its line", sign_at(bufnr, 21) == "LfcCoverageNever", tostring(sign_at(bufnr, 21)))
  check("a covered sign on a reached line (the state's header)", sign_at(bufnr, 2) == "LfcCoverageCovered",
    tostring(sign_at(bufnr, 2)))
  check("no sign on a line without items (a blank one)", sign_at(bufnr, 1) == nil, tostring(sign_at(bufnr, 1)))

  -- With FILE: a report of the tests but one; the signs go into a file opened afterwards.
  local report = workspace .. "/coverage.json"
  vim.fn.system({ "lfc", "test", ".", "--coverage=json", "--coverage-out", report,
    "--skip", "a part dropped on the way ends in Error" })
  check("lfc test wrote the report", vim.v.shell_error == 0 and vim.fn.filereadable(report) == 1)
  vim.cmd("LfcCoverage " .. vim.fn.fnameescape(report))
  local texts = {}
  for _, entry in ipairs(vim.fn.getqflist()) do
    texts[#texts + 1] = vim.fn.fnamemodify(vim.api.nvim_buf_get_name(entry.bufnr), ":t") .. ":" .. entry.lnum .. ":"
      .. entry.col .. " " .. entry.text
  end
  local dropped = "pick_and_place.lf:66:5 port dropped of watch_grip never taken"
  check("the left-out test's port is in the quickfix list", vim.tbl_contains(texts, dropped), vim.inspect(texts))
  check("…and the sign of the earlier run is still right", sign_at(bufnr, 21) == "LfcCoverageNever")
  vim.cmd("edit " .. vim.fn.fnameescape(workspace .. "/pick_and_place/sources/pick_and_place.lf"))
  local later = vim.api.nvim_get_current_buf()
  check("a file opened later gets its signs", sign_at(later, 66) == "LfcCoverageNever", tostring(sign_at(later, 66)))

  -- A file that is not a report: an error message, nothing replaced.
  local messages = {}
  local original = vim.notify
  vim.notify = function(message, level) table.insert(messages, { message = message, level = level }) end
  local bad = require("lfc.coverage").show(workspace .. "/lfc.toml")
  vim.notify = original
  check("a file that is not a report is refused", bad == nil and #messages == 1
    and messages[1].level == vim.log.levels.ERROR and messages[1].message:find("not a coverage.json", 1, true) ~= nil,
    vim.inspect(messages))
  check("…and the quickfix list is left as it was", #vim.fn.getqflist() == #texts)
  -- The workspace is in Neovim's own temporary folder, removed when it exits.
end)
if not ok then check("coverage test ran to the end", false, tostring(err)) end
finish()
