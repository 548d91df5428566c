-- :LfcExplore, run from run.lua with its `check`: the real `lfc explore` on the fixture of the
-- VS Code suite (editors/vscode/test/fixtures/explore: a hang when the grasp fails, a port and
-- a state never reached) fills the quickfix list; lfc's usage errors and output that is not
-- JSON lines are reported with stderr and leave the list alone.
return function(check, timeout)
  local explore = require("lfc.explore")
  local cell = vim.fn.fnamemodify(debug.getinfo(1, "S").source:sub(2), ":p:h") .. "/../../vscode/test/fixtures/explore"
  cell = vim.fn.fnamemodify(cell, ":p"):gsub("/$", "")
  local grip = cell .. "/sources/grip.lf"
  check(":LfcExplore exists", vim.fn.exists(":LfcExplore") == 2)

  local notified = {}
  local original_notify = vim.notify
  vim.notify = function(message, level)
    table.insert(notified, { message = message, level = level })
  end
  local function explored(command)
    explore.last = nil
    notified = {}
    vim.cmd(command)
    local running = explore.last == nil
    vim.wait(timeout, function() return explore.last ~= nil end, 50)
    return explore.last, running
  end

  vim.cmd("edit " .. vim.fn.fnameescape(grip))
  vim.fn.setqflist({}, "r", { title = "before", items = {} })
  local result, running = explored("LfcExplore --world " .. vim.fn.fnameescape(cell .. "/world.toml") .. " --max-time 5")
  check(":LfcExplore runs in the background (the command returns before lfc ends)", running)
  if check(":LfcExplore ends with exit 1 (a violation)", result ~= nil and result.code == 1, vim.inspect(result)) then
    local list = vim.fn.getqflist({ title = 1, items = 1 })
    local lines = vim.fn.readfile(grip)
    local function word(item)
      return (lines[item.lnum] or ""):sub(item.col):match("^[%w_]+") or ""
    end
    local items = list.items
    check("the quickfix list is titled lfc explore grip.lf", list.title == "lfc explore grip.lf", list.title)
    check("…holds the hang (E) and the dead port and state (W)", #items == 3 and items[1].type == "E" and items[2].type == "W"
      and items[3].type == "W", vim.inspect(items))
    if #items == 3 then
      local release = vim.fn.index(lines, "  release {") + 1
      check("the hang is in grip.lf at `done`'s condition, with its kind, state and choice",
        vim.api.nvim_buf_get_name(items[1].bufnr) == grip and lines[items[1].lnum]:find("port done service", 1, true) ~= nil
          and word(items[1]) == "service" and items[1].text:find("hang in `grip.close`", 1, true) ~= nil
          and items[1].text:find("gripper.grasp call 1: error", 1, true) ~= nil, vim.inspect(items[1]))
      check("the dead port is on `port dropped`", lines[items[2].lnum]:find("port dropped", 1, true) ~= nil
        and items[2].text:find("port `dropped` of `grip.close` is never taken", 1, true) ~= nil, vim.inspect(items[2]))
      check("the dead state is in `release`", release > 0 and items[3].lnum >= release and word(items[3]) ~= ""
        and items[3].text:find("state `grip.release` is never activated", 1, true) ~= nil, vim.inspect(items[3]))
    end
    check("the quickfix window is open", vim.fn.getqflist({ winid = 1 }).winid ~= 0)
    check("the summary is notified", #notified >= 1 and notified[#notified].message:match("^lfc explore grip: 1 violation %(") ~= nil
      and notified[#notified].level == vim.log.levels.WARN, vim.inspect(notified))
  end
  vim.cmd("cclose")

  -- A usage error (exit 2): the message carries stderr; the list stays as it was.
  vim.cmd("edit " .. vim.fn.fnameescape(grip))
  local before = vim.fn.getqflist({ title = 1 }).title
  result = explored("LfcExplore --world /nonexistent/world.toml")
  check("a missing world ends with exit 2, reported as an error with stderr", result ~= nil and result.code == 2
    and result.level == vim.log.levels.ERROR and result.message:find("nonexistent/world.toml", 1, true) ~= nil, vim.inspect(result))
  check("…and leaves the quickfix list alone", vim.fn.getqflist({ title = 1 }).title == before)

  -- Output that is not JSON lines (a crash) is named, not parsed.
  local objects, malformed = explore.decode({ '{"kind":"end","machine":"m"}', "thread 'main' panicked", "" })
  check("a line that is not JSON is named by its number", objects == nil and malformed.line == 2, vim.inspect(malformed))
  local message, level = explore.summary("m.lf", 101, {}, { "note: a backtrace" }, malformed)
  check("…in an error that shows stderr", level == vim.log.levels.ERROR and message:find("line 2", 1, true) ~= nil
    and message:find("note: a backtrace", 1, true) ~= nil, message)
  local clean = explore.summary("m.lf", 0, { { kind = "end", machine = "m", runs = 3, states = 4, complete = true } }, {})
  check("a clean search says so", clean == "lfc explore m: no violations (3 runs, 4 states)", clean)
  local spent = explore.summary("m.lf", 3, { { kind = "end", machine = "m", runs = 9, states = 9, complete = false, incomplete = "the wall-clock budget" } }, {})
  check("exit 3 says the budget ran out", spent:find("the budget ran out (the wall-clock budget)", 1, true) ~= nil, spent)
  vim.notify = original_notify
end
