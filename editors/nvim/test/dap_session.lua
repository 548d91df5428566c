-- A real nvim-dap session against `lfc dap`, run by editors/test.sh on Neovim >= 0.11 as
--   nvim --headless --clean --cmd "set rtp^=editors/nvim" --cmd "set rtp^=$NVIM_DAP" \
--     -c "luafile editors/nvim/test/dap_session.lua"
-- with nvim-dap's own source unpacked at $NVIM_DAP (never kept in the project) and `lfc` on
-- PATH. As a user would: the plugin's adapter and first configuration (the current file) with a
-- world where the grasp succeeds after 0.25 s, a breakpoint on grip.lf's `setResult` line, the
-- stack, the Lua table `grasp` expanded in the Scopes widget, the REPL (a Lua local, an LF
-- expression), step over, step back, continue and the exit code. Prints one line per check and
-- "N passed, N failed"; exits non-zero on failure. LFC_DAP_LOG=1: nvim-dap logs every message
-- (TRACE) to its log file (stdpath("log")/dap.log).
local here = vim.fn.fnamemodify(debug.getinfo(1, "S").source:sub(2), ":p:h")
local repo = vim.fn.fnamemodify(here, ":h:h:h")
local grip = repo .. "/examples/motion_lib/sources/grip.lf"
local world = repo .. "/tests/dap/fixtures/grasp_later.toml" -- success { width = 0.018 } after 0.25 s
local SET_RESULT_LINE = 36 -- setResult({ grasped = true, width = grasp.result.width })
local PORT_HELD_LINE = 16 -- port held result ~= nil and result.grasped
local timeout = tonumber(vim.env.LFC_NVIM_TIMEOUT or "") or 30000

local tap = dofile(here .. "/tap.lua")
local out, check, finish = tap.out, tap.check, tap.finish

local ok, err = pcall(function()
  local dap = require("dap")
  if vim.env.LFC_DAP_LOG then dap.set_log_level("TRACE") end
  out("nvim-dap: " .. vim.fn.fnamemodify(debug.getinfo(dap.run, "S").source:sub(2), ":p:h:h"))
  vim.cmd.edit(grip)
  check("the plugin registered nvim-dap's `lf` adapter and configurations",
    type(dap.adapters.lf) == "function" and type(dap.configurations.lf) == "table", vim.inspect(dap.adapters))

  local events = { stopped = 0 }
  dap.listeners.after.event_stopped["lfc-test"] = function(_, body)
    events.stopped = events.stopped + 1
    events.reason = body.reason
  end
  dap.listeners.after.event_exited["lfc-test"] = function(_, body)
    events.exit_code = body.exitCode
  end
  dap.listeners.after.event_terminated["lfc-test"] = function()
    events.terminated = true
  end

  --- Waits for stop number `n` and the stack nvim-dap fetches for it (frame ids are never
  --- reused, so a new top frame is that stop's); returns the session.
  local last_frame
  local function stop(n)
    local session
    vim.wait(timeout, function()
      session = dap.session()
      local frame = session and session.current_frame
      return events.stopped >= n and frame ~= nil and frame.id ~= last_frame
    end, 20)
    last_frame = session and session.current_frame and session.current_frame.id
    return session
  end
  local function top(session)
    return session and session.current_frame or {}
  end
  local function frame_names(session)
    local names = {}
    for _, frame in ipairs(session.threads[session.stopped_thread_id].frames) do
      table.insert(names, frame.name)
    end
    return names
  end

  -- A breakpoint on the Lua line, then the plugin's "current file" configuration in a world.
  vim.api.nvim_win_set_cursor(0, { SET_RESULT_LINE, 0 })
  dap.toggle_breakpoint()
  local config = vim.tbl_extend("force", dap.configurations.lf[1], { world = world })
  check("the first configuration debugs the current file", config.program == "${file}", vim.inspect(config))
  dap.run(config)
  local session = stop(1)
  check("the session stops at the breakpoint", session ~= nil and events.reason == "breakpoint",
    vim.inspect(events))
  if session == nil then return end
  local frame = top(session)
  check("…on grip.lf's setResult line (a Lua frame)", frame.line == SET_RESULT_LINE
    and frame.source ~= nil and frame.source.path == grip, vim.inspect(frame))
  local names = frame_names(session)
  check("the stack: the Lua frame, then close, then grip", #names == 3 and names[2] == "grip.close"
    and names[3] == "grip" and names[1]:find("(Lua line", 1, true) ~= nil, vim.inspect(names))
  check("supportsStepBack", session.capabilities.supportsStepBack == true)

  -- The Scopes widget: `grasp` (an operation) opens with <CR> and shows its fields.
  local widgets = require("dap.ui.widgets")
  local scopes = widgets.sidebar(widgets.scopes)
  scopes.open()
  local function scope_lines()
    return vim.api.nvim_buf_get_lines(vim.api.nvim_win_get_buf(scopes.win), 0, -1, false)
  end
  local grasp_line
  vim.wait(timeout, function()
    for i, line in ipairs(scope_lines()) do
      if line:match("^%s*grasp: ") then
        grasp_line = i
        return true
      end
    end
    return false
  end, 20)
  check("the Scopes widget lists the Lua local `grasp`", grasp_line ~= nil, table.concat(scope_lines(), "\n"))
  if grasp_line ~= nil then
    local indent = #scope_lines()[grasp_line]:match("^%s*")
    --- The lines just under `grasp`, indented deeper: its children once expanded.
    local function children()
      local found = {}
      for i, line in ipairs(scope_lines()) do
        if i > grasp_line then
          if #line:match("^%s*") <= indent then break end
          found[line:match("^%s*(.-)$")] = true
        end
      end
      return found
    end
    check("…closed at first", next(children()) == nil, table.concat(scope_lines(), "\n"))
    vim.api.nvim_set_current_win(scopes.win)
    vim.api.nvim_win_set_cursor(scopes.win, { grasp_line, 0 })
    require("dap.ui").trigger_actions({ mode = "first" }) -- what the widget maps <CR> to
    vim.wait(timeout, function() return children()['status: "success"'] end, 20)
    local shown = children()
    check("<CR> on `grasp` expands it: its fields status, result, error appear", shown['status: "success"']
      and shown['result: {"width":0.018}'] and shown["error: nil"], table.concat(scope_lines(), "\n"))
    scopes.close()
  end

  -- The REPL: a Lua local in the Lua frame, then an LF expression at the state's frame.
  local repl = require("dap.repl")
  repl.open()
  local function repl_answer(expression)
    local buf
    for _, b in ipairs(vim.api.nvim_list_bufs()) do
      if vim.bo[b].filetype == "dap-repl" then buf = b end
    end
    local start = vim.api.nvim_buf_line_count(buf)
    repl.execute(expression)
    local answer
    vim.wait(timeout, function()
      local lines = vim.api.nvim_buf_get_lines(buf, start, -1, false)
      for _, line in ipairs(lines) do
        local text = line:gsub("^dap> ", "")
        if text ~= "" and text ~= expression then
          answer = text
          return true
        end
      end
      return false
    end, 20)
    return answer
  end
  check("the REPL evaluates the Lua local `grasp.result.width`", repl_answer("grasp.result.width") == "0.018")
  dap.up()
  vim.wait(timeout, function() return top(session).name == "grip.close" end, 20)
  check("dap.up() selects the state frame", top(session).name == "grip.close", vim.inspect(top(session)))
  check("…where the REPL evaluates the LF expression `parameter.width`", repl_answer("parameter.width") == "0.04")
  check("…and `service(\"gripper\").operation(\"grasp\").status`",
    repl_answer('service("gripper").operation("grasp").status') == '"success"')

  -- Step over: the script's next lines Lua reports (a jump's end), then close's port `held`.
  local overs = 0
  repeat
    overs = overs + 1
    dap.step_over()
    session = stop(1 + overs)
  until overs >= 5 or top(session).line == PORT_HELD_LINE
  check("step over goes on to close's port `held` (line 16)", top(session).line == PORT_HELD_LINE
    and top(session).name == "grip.close" and events.reason == "step", vim.inspect(top(session)))

  -- Step back as many times: the breakpoint's Lua line again, the same stack.
  for i = 1, overs do
    dap.step_back()
    session = stop(1 + overs + i)
  end
  check("step back returns to the setResult line", top(session).line == SET_RESULT_LINE
    and vim.deep_equal(frame_names(session), names), vim.inspect(top(session)))
  check("…where `grasp` is the same", repl_answer("grasp.status") == '"success"')

  -- Continue: no breakpoint is left, the run ends through grip's `success`, exit code 0.
  dap.clear_breakpoints()
  dap.continue()
  vim.wait(timeout, function() return events.exit_code ~= nil and events.terminated end, 20)
  check("continue runs to the end: exited with code 0, terminated", events.exit_code == 0
    and events.terminated == true, vim.inspect(events))
end)
if not ok then check("the nvim-dap test ran to the end", false, tostring(err)) end
finish()
