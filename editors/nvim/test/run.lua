-- Headless Neovim test of the lfc plugin, run by editors/test.sh as
--   nvim --headless --clean --cmd "set rtp^=editors/nvim" -c "luafile editors/nvim/test/run.lua"
-- with `lfc` on PATH and no user configuration. Prints one line per check and
-- "N passed, N failed" at the end; exits non-zero on failure.
local here = vim.fn.fnamemodify(debug.getinfo(1, "S").source:sub(2), ":p:h")
local fixture = here .. "/fixture"
local samples = here .. "/samples"
local timeout = tonumber(vim.env.LFC_NVIM_TIMEOUT or "") or 30000

local tap = dofile(here .. "/tap.lua")
local out, check, finish = tap.out, tap.check, tap.finish

local function names_at(line, col)
  local names = {}
  for _, id in ipairs(vim.fn.synstack(line, col)) do
    table.insert(names, vim.fn.synIDattr(id, "name"))
  end
  return names
end
local function has_name(names, pattern)
  for _, name in ipairs(names) do
    if name:match(pattern) then return true end
  end
  return false
end
--- Column (1-based) of the first `text` on `line` of the current buffer.
local function col_of(line, text, nth)
  local content = vim.api.nvim_buf_get_lines(0, line - 1, line, false)[1] or ""
  local start = 0
  for _ = 1, nth or 1 do
    start = content:find(text, start + 1, true)
    if start == nil then return nil end
  end
  return start
end
local function syntax_check(name, line, text, pattern, negate, nth)
  local col = col_of(line, text, nth)
  if not col then return check(name, false, ("%q not on line %d"):format(text, line)) end
  local names = names_at(line, col)
  local ok = has_name(names, pattern)
  if negate then ok = not ok end
  return check(name, ok, table.concat(names, " "))
end

local ok, err = pcall(function()
  out("# Neovim " .. tostring(vim.version().major) .. "." .. tostring(vim.version().minor) .. "." .. tostring(vim.version().patch))
  check("plugin loaded from the runtimepath", vim.g.loaded_lfc == true)
  check(":LfcDiagram exists", vim.fn.exists(":LfcDiagram") == 2)

  -- A missing binary: no start, one message that says how to fix it.
  local notified = {}
  local original_notify = vim.notify
  vim.notify = function(message, level)
    table.insert(notified, { message = message, level = level })
  end
  vim.g.lfc_path = "/nonexistent/lfc"
  local missing = require("lfc").binary()
  vim.wait(100, function() return #notified > 0 end, 10)
  vim.notify = original_notify
  vim.g.lfc_path = nil
  check("a bad g:lfc_path gives no binary", missing == nil)
  check("…and a notification with the fix", #notified == 1 and notified[1].message:find("g:lfc_path", 1, true) ~= nil
    and notified[1].message:find("cargo install", 1, true) ~= nil, vim.inspect(notified))
  check("lfc is found on PATH without settings", require("lfc").binary() ~= nil)

  -- Filetype detection by content.
  vim.cmd("edit " .. vim.fn.fnameescape(samples .. "/lingua_franca.lf"))
  vim.wait(50)
  check("a Lingua Franca .lf file is not filetype lf", vim.bo.filetype ~= "lf", vim.bo.filetype)
  vim.cmd("augroup lfc_test_other | autocmd BufRead *.lf set filetype=linguafranca | augroup END")
  vim.cmd("edit " .. vim.fn.fnameescape(samples .. "/syntax_sample.lf"))
  vim.wait(50)
  check("content wins over another plugin's *.lf autocommand", vim.bo.filetype == "lf", vim.bo.filetype)
  vim.cmd("autocmd! lfc_test_other")
  -- Franka's corpus as the other suites find it: LFC_CORPUS, else ../shared/corpus beside the
  -- repository; a clone without it skips this check with one line (with CI set, it fails).
  local corpus_root = (vim.env.LFC_CORPUS ~= nil and vim.env.LFC_CORPUS ~= "") and vim.env.LFC_CORPUS
    or (here .. "/../../../../shared/corpus")
  local corpus = vim.fn.fnamemodify(corpus_root .. "/the_reference_platform", ":p")
  local ci = vim.env.CI ~= nil and vim.env.CI ~= "" and vim.env.CI ~= "0" and vim.env.CI ~= "false"
  -- Empty without the corpus: the syntax checks over it below then have nothing to read.
  local sources = vim.fn.globpath(corpus, "**/sources/*.lf", false, true)
  if vim.fn.isdirectory(corpus) == 0 and not ci then
    out("skipped: Franka's corpus is not at " .. corpus_root .. "; set LFC_CORPUS to run the corpus checks")
  else
    local misjudged = {}
    for _, source in ipairs(sources) do
      if require("lfc.ftdetect").classify(vim.fn.readfile(source, "", 50)) ~= "lf" then
        table.insert(misjudged, source)
      end
    end
    check("all 11 corpus sources are recognised as Lingua Franka", #sources == 11 and #misjudged == 0,
      #sources .. " found; misjudged: " .. table.concat(misjudged, ", "))
  end
  check("comments before the root are skipped", require("lfc.ftdetect").classify({ "-- a comment", "", "app {" }) == "lf")
  check("a root on its own line is recognised", require("lfc.ftdetect").classify({ "app", "{" }) == "lf")
  check("a comment-only file is undecided", require("lfc.ftdetect").classify({ "-- only a comment" }) == nil)
  local scratch = vim.fn.tempname() .. ".lf"
  vim.cmd("edit " .. vim.fn.fnameescape(scratch))
  check("a new empty .lf file is filetype lf", vim.bo.filetype == "lf", vim.bo.filetype)
  vim.cmd("bwipeout!")

  -- Syntax: our own file, Lua embedded in scripts.
  vim.cmd("edit " .. vim.fn.fnameescape(samples .. "/syntax_sample.lf"))
  vim.cmd("syntax on")
  check("syntax is lf", vim.b.current_syntax == "lf", tostring(vim.b.current_syntax))
  syntax_check("state name", 1, "syntax_sample", "^lfStateName$")
  syntax_check("port name", 2, "done", "^lfPortName$")
  syntax_check("-- after code is a comment", 2, "-- after", "^lfComment$")
  syntax_check("code before -- is not a comment", 2, "child", "^lfComment$", true)
  syntax_check("--> is the first-child marker", 3, "-->", "^lfFirstChild$")
  syntax_check("--> is not a comment", 3, "-->", "^lfComment$", true)
  syntax_check("Lua `local` in entry", 6, "local", "^lua")
  syntax_check("Lua `local` is inside the script region", 6, "local", "^lfLuaScript$")
  syntax_check("Lua comment in entry", 6, "-- lua", "^luaComment")
  syntax_check("Lua `if` in entry", 7, "if", "^lua")
  syntax_check("Lua in action", 10, "setResult", "^lfLuaScript$")
  syntax_check("the action condition is LF", 10, "child", "^lfBuiltin$")
  syntax_check("LF resumes after the script", 11, "where", "^lua", true)
  syntax_check("string", 11, "a\\tb", "^lfString$")
  syntax_check("escape", 11, "\\t", "^lfEscape$")
  syntax_check("number", 11, "1.5", "^lfNumber$")
  syntax_check("bad number", 11, "0x1F", "^lfNumberError$")
  vim.cmd("bwipeout!")

  -- Syntax over the corpus: no error groups in valid files, no script region left open.
  local errors, leaks = {}, {}
  for _, source in ipairs(sources) do
    vim.cmd("edit " .. vim.fn.fnameescape(source))
    local count = vim.api.nvim_buf_line_count(0)
    for line = 1, count do
      local text = vim.api.nvim_buf_get_lines(0, line - 1, line, false)[1]
      local col = 0
      while true do
        col = text:find("[%d\\]", col + 1)
        if col == nil then break end
        local name = vim.fn.synIDattr(vim.fn.synID(line, col, 1), "name")
        if name:match("Error$") then table.insert(errors, vim.fn.fnamemodify(source, ":t") .. ":" .. line .. ":" .. col .. " " .. name) end
      end
    end
    local last = vim.api.nvim_buf_get_lines(0, count - 1, count, false)[1]
    local names = names_at(count, math.max(1, #last))
    if has_name(names, "Script") or has_name(names, "^lua") then
      table.insert(leaks, vim.fn.fnamemodify(source, ":t") .. ": " .. table.concat(names, " "))
    end
    vim.cmd("bwipeout!")
  end
  check("no error highlight in the valid corpus files", #errors == 0, table.concat(errors, "; "))
  check("no script region runs to the end of a corpus file", #leaks == 0, table.concat(leaks, "; "))

  -- nvim-dap. First without it: nothing is registered and nothing complains.
  local lfc_dap = require("lfc.dap")
  notified = {}
  vim.notify = function(message, level)
    table.insert(notified, { message = message, level = level })
  end
  check("without nvim-dap: no dap module, setup() registers nothing", package.loaded.dap == nil and lfc_dap.setup() == false)
  check("…it waits for nvim-dap on lf buffers", #vim.api.nvim_get_autocmds({ group = "lfc_dap" }) == 1)
  vim.v.errmsg = ""
  vim.cmd("edit " .. vim.fn.fnameescape(samples .. "/syntax_sample.lf"))
  vim.wait(50)
  check("…opening an lf buffer without nvim-dap raises nothing", #notified == 0 and vim.v.errmsg == "", vim.inspect(notified) .. vim.v.errmsg)
  vim.cmd("bwipeout!")

  -- With it: nvim-dap cannot be downloaded here, so a stand-in module `dap` (the two tables of
  -- nvim-dap that plugins fill, dap.adapters and dap.configurations) goes on the runtimepath,
  -- as if a plugin manager had loaded nvim-dap after this plugin.
  local standin = vim.fn.tempname()
  vim.fn.mkdir(standin .. "/lua", "p")
  vim.fn.writefile({ "-- stands in for nvim-dap in lfc's Neovim test", "return { adapters = {}, configurations = {} }" }, standin .. "/lua/dap.lua")
  vim.opt.runtimepath:append(standin)
  local demo_file = fixture .. "/demo/sources/demo.lf"
  vim.cmd("edit " .. vim.fn.fnameescape(demo_file))
  local dap = package.loaded.dap
  check("an lf buffer registers dap.adapters.lf once nvim-dap is there", dap ~= nil and type(dap.adapters.lf) == "function",
    vim.inspect(dap and dap.adapters))
  check("…and stops waiting", #vim.api.nvim_get_autocmds({ group = "lfc_dap" }) == 0)
  local adapter
  if dap ~= nil and type(dap.adapters.lf) == "function" then
    dap.adapters.lf(function(value) adapter = value end, { type = "lf", request = "launch", name = "x", program = demo_file })
  end
  check("the adapter runs `lfc dap` with the language server's binary", adapter ~= nil and adapter.type == "executable"
    and adapter.command == require("lfc").binary() and vim.deep_equal(adapter.args, { "dap" }), vim.inspect(adapter))
  check("…in the machine's workspace root, inheriting the environment", adapter ~= nil and adapter.options.cwd == fixture
    and adapter.options.env == nil, vim.inspect(adapter))
  vim.g.lfc_library_path = { "/libs/one", "/libs/two.bundle" }
  dap.adapters.lf(function(value) adapter = value end, { program = demo_file })
  vim.g.lfc_library_path = nil
  check("g:lfc_library_path reaches it as LFC_LIB_PATH, over the inherited environment", adapter.options.env ~= nil
    and adapter.options.env.LFC_LIB_PATH:find("^/libs/one:/libs/two%.bundle") ~= nil and adapter.options.env.PATH == vim.env.PATH,
    vim.inspect(adapter.options.env and adapter.options.env.LFC_LIB_PATH))
  local configurations = dap and dap.configurations.lf or {}
  local first = configurations[1] or {}
  check("a default configuration debugs the current file", first.type == "lf" and first.request == "launch"
    and first.program == "${file}" and type(first.name) == "string", vim.inspect(configurations))
  check("a second one asks for a world file", configurations[2] ~= nil and configurations[2].program == "${file}"
    and type(configurations[2].world) == "function", vim.inspect(configurations[2]))
  local reached = false
  vim.g.lfc_path = "/nonexistent/lfc"
  package.loaded.lfc = nil -- forget that a missing binary was reported already
  dap.adapters.lf(function() reached = true end, { program = demo_file })
  vim.wait(100, function() return #notified > 0 end, 10)
  vim.g.lfc_path = nil
  package.loaded.lfc = nil
  check("without an lfc the session does not start, and says why", not reached and #notified == 1
    and notified[1].message:find("g:lfc_path", 1, true) ~= nil, vim.inspect(notified))
  local mine = { type = "server", port = 1 }
  package.loaded.dap = { adapters = { lf = mine }, configurations = { lf = { { name = "mine" } } } }
  lfc_dap.setup()
  check("the user's own adapter and configurations are kept", package.loaded.dap.adapters.lf == mine
    and package.loaded.dap.configurations.lf[1].name == "mine")
  package.loaded.dap = { adapters = {}, configurations = {} }
  vim.g.lfc_dap = false
  check("g:lfc_dap = false registers nothing", lfc_dap.setup() == false and package.loaded.dap.adapters.lf == nil)
  vim.g.lfc_dap = nil
  package.loaded.dap = dap
  vim.notify = original_notify

  -- The adapter's command is a DAP server: `initialize` over stdio, as nvim-dap sends it.
  vim.fn.system({ require("lfc").binary(), "dap", "--help" })
  if vim.v.shell_error ~= 0 then
    out("# skipped: the initialize round trip, because this lfc has no `dap` subcommand yet")
  elseif adapter ~= nil then
    local received = ""
    local job = vim.fn.jobstart({ adapter.command, unpack(adapter.args) }, {
      cwd = fixture,
      on_stdout = function(_, data) received = received .. table.concat(data, "\n") end,
    })
    local body = vim.fn.json_encode({ seq = 1, type = "request", command = "initialize",
      arguments = { clientID = "neovim", adapterID = "lf", pathFormat = "path", linesStartAt1 = true, columnsStartAt1 = true } })
    vim.fn.chansend(job, "Content-Length: " .. #body .. "\r\n\r\n" .. body)
    local response
    vim.wait(timeout, function()
      local length, rest = received:match("Content%-Length: (%d+)\r\n\r\n(.*)")
      if length == nil or #rest < tonumber(length) then return false end
      response = vim.fn.json_decode(rest:sub(1, tonumber(length)))
      return true
    end, 20)
    vim.fn.jobstop(job)
    check("`lfc dap` answers nvim-dap's initialize", type(response) == "table" and response.type == "response"
      and response.command == "initialize" and response.success == true, received)
  end

  -- The language server: attaches by itself, publishes diagnostics, answers definition.
  vim.cmd("edit " .. vim.fn.fnameescape(fixture .. "/demo/sources/broken.lf"))
  local broken = vim.api.nvim_get_current_buf()
  check("fixture filetype is lf", vim.bo.filetype == "lf", vim.bo.filetype)
  local lfc = require("lfc")
  local attached = vim.wait(timeout, function()
    local client = lfc.client(broken)
    return client ~= nil and client.initialized ~= false
  end, 50)
  if not check("lfc lsp attached by itself", attached) then return end
  local client = lfc.client(broken)
  check("the client runs lfc lsp", type(client.config.cmd) == "function" or (client.config.cmd[2] == "lsp"), vim.inspect(client.config.cmd))
  check("root is the fixture workspace", client.config.root_dir == fixture, tostring(client.config.root_dir))

  local found
  local got_diagnostic = vim.wait(timeout, function()
    for _, diagnostic in ipairs(vim.diagnostic.get(broken)) do
      if diagnostic.lnum == 2 then
        found = diagnostic
        return true
      end
    end
    return false
  end, 50)
  local all = {}
  for _, diagnostic in ipairs(vim.diagnostic.get(broken)) do
    table.insert(all, ("%d: %s %s"):format(diagnostic.lnum + 1, tostring(diagnostic.code), diagnostic.message))
  end
  check("a diagnostic from lfc on line 3 (port Error without condition)", got_diagnostic, table.concat(all, "; "))
  if found then
    check("it is lfc's LF0015", tostring(found.code) == "LF0015", tostring(found.code) .. " " .. found.message)
  end

  vim.cmd("edit " .. vim.fn.fnameescape(fixture .. "/demo/sources/demo.lf"))
  local demo = vim.api.nvim_get_current_buf()
  vim.wait(timeout, function()
    return lfc.client(demo) ~= nil
  end, 50)
  check("the same client serves the second file", lfc.client(demo) ~= nil and lfc.client(demo).id == client.id)
  local col = col_of(6, "finish")
  vim.api.nvim_win_set_cursor(0, { 6, col - 1 })
  vim.lsp.buf.definition()
  local jumped = vim.wait(timeout, function()
    return vim.api.nvim_win_get_cursor(0)[1] == 9
  end, 50)
  check("go to definition of `-> finish` lands on line 9", jumped, "cursor on line " .. vim.api.nvim_win_get_cursor(0)[1])

  vim.cmd("LfcDiagram")
  local diagram
  vim.wait(timeout, function()
    for _, buf in ipairs(vim.api.nvim_list_bufs()) do
      if vim.api.nvim_buf_get_name(buf):match("lfc%-diagram://demo%.lf$") then
        diagram = buf
        return true
      end
    end
    return false
  end, 50)
  if check(":LfcDiagram opens the Mermaid text in a split", diagram ~= nil and vim.fn.bufwinid(diagram) ~= -1) then
    local text = table.concat(vim.api.nvim_buf_get_lines(diagram, 0, -1, false), "\n")
    check("the diagram names the states", text:find("start", 1, true) ~= nil and text:find("finish", 1, true) ~= nil, text)
    check("the diagram buffer is a scratch buffer", vim.bo[diagram].buftype == "nofile")
  end

  -- Signature help inside a Lua script: the state's resultType, as the editor shows it.
  vim.cmd("edit " .. vim.fn.fnameescape(fixture .. "/demo/sources/sig.lf"))
  local sig = vim.api.nvim_get_current_buf()
  vim.wait(timeout, function() return lfc.client(sig) ~= nil end, 50)
  local sig_col = col_of(9, "grasped")
  vim.api.nvim_win_set_cursor(0, { 9, sig_col - 1 })
  local params = { textDocument = { uri = vim.uri_from_bufnr(sig) }, position = { line = 8, character = sig_col - 1 } }
  local responses = vim.lsp.buf_request_sync(sig, "textDocument/signatureHelp", params, timeout) or {}
  local help
  for _, response in pairs(responses) do
    if response.result then help = response.result end
  end
  local signature = help and help.signatures and help.signatures[1]
  check("signature help in a script shows setResult with the state's resultType",
    signature ~= nil and signature.label == "setResult({ grasped: bool, width: float })", vim.inspect(help))
  check("…with Markdown documentation and label offsets, as Neovim declares", signature ~= nil
    and type(signature.documentation) == "table" and signature.documentation.kind == "markdown"
    and vim.deep_equal(signature.parameters[1].label, { 10, 41 }), vim.inspect(signature))
  vim.lsp.buf.signature_help()
  local shown
  vim.wait(timeout, function()
    for _, win in ipairs(vim.api.nvim_list_wins()) do
      if vim.api.nvim_win_get_config(win).relative ~= "" then
        local lines = vim.api.nvim_buf_get_lines(vim.api.nvim_win_get_buf(win), 0, -1, false)
        local text = table.concat(lines, "\n")
        if text:find("setResult({ grasped: bool", 1, true) then
          shown = text
          return true
        end
      end
    end
    return false
  end, 50)
  check("vim.lsp.buf.signature_help() shows it in a floating window", shown ~= nil, tostring(shown))

  dofile(here .. "/explore.lua")(check, timeout) -- :LfcExplore
end)
if not ok then check("test script ran to the end", false, tostring(err)) end
finish()
