-- lfc for Neovim: starts `lfc lsp` for Lingua Franka buffers and provides :LfcDiagram and
-- :LfcExplore (lua/lfc/explore.lua: `lfc explore` into the quickfix list), :LfcCoverage
-- (lua/lfc/coverage.lua); with
-- nvim-dap installed, lua/lfc/dap.lua registers the `lf` debug adapter (`lfc dap`).
--
-- Neovim >= 0.11: lsp/lfc.lua is the server config and the plugin calls vim.lsp.enable("lfc").
-- Older Neovim (Debian's 0.7): a FileType autocommand starts `lfc lsp` with
-- vim.lsp.start_client and attaches it, one client per workspace root.
--
-- Settings (all optional):
--   vim.g.lfc_path          the lfc binary (default: `lfc` on PATH)
--   vim.g.lfc_library_path  list of library folders / .bundle files (LFC_LIB_PATH)
--   vim.g.lfc_autostart     false to start nothing by itself
--   vim.g.lfc_dap           false to register no nvim-dap adapter
local M = {}

local uv = vim.uv or vim.loop

-- Deferred: an error message raised inside a FileType/BufRead autocommand would abort it.
local function notify(message, level)
  vim.schedule(function()
    vim.notify(message, level)
  end)
end

local function exists(path)
  return uv.fs_stat(path) ~= nil
end

local function dirname(path)
  return vim.fn.fnamemodify(path, ":h")
end

--- The workspace root for a file: the nearest folder with lfc.toml or .git; else, for a file in
--- a bundle (a folder with manifest.json), the folder that holds the bundle; else its folder.
function M.root_dir(file)
  if file == nil or file == "" then return uv.cwd() end
  local start = dirname(vim.fn.fnamemodify(file, ":p"))
  local directory = start
  local bundle
  while true do
    if exists(directory .. "/lfc.toml") or exists(directory .. "/.git") then return directory end
    if bundle == nil and exists(directory .. "/manifest.json") then bundle = directory end
    local parent = dirname(directory)
    if parent == directory then break end
    directory = parent
  end
  if bundle ~= nil then return dirname(bundle) end
  return start
end

--- The lfc binary, or nil (after telling the user once how to fix it).
local warned = false
function M.binary()
  local configured = vim.g.lfc_path
  if type(configured) == "string" and configured ~= "" then
    local path = vim.fn.exepath(vim.fn.expand(configured))
    if path ~= "" then return path end
    if not warned then
      warned = true
      notify(
        ("lfc: g:lfc_path is %q, which is not an executable. Fix g:lfc_path or install lfc (cargo install --path crates/lfc)."):format(configured),
        vim.log.levels.ERROR
      )
    end
    return nil
  end
  local path = vim.fn.exepath("lfc")
  if path ~= "" then return path end
  if not warned then
    warned = true
    notify(
      "lfc: `lfc` is not on PATH, so `lfc lsp` cannot start. Install it (cargo install --path crates/lfc) or set vim.g.lfc_path.",
      vim.log.levels.ERROR
    )
  end
  return nil
end

--- The environment of lfc lsp: LFC_LIB_PATH from g:lfc_library_path.
function M.cmd_env()
  local library = vim.g.lfc_library_path
  if type(library) == "string" then library = { library } end
  if type(library) ~= "table" or #library == 0 then return nil end
  local entries = {}
  for _, entry in ipairs(library) do
    table.insert(entries, vim.fn.fnamemodify(vim.fn.expand(entry), ":p"))
  end
  local inherited = vim.env.LFC_LIB_PATH
  if inherited ~= nil and inherited ~= "" then table.insert(entries, inherited) end
  return { LFC_LIB_PATH = table.concat(entries, ":") }
end

-- Clients started for old Neovim, by root.
local clients = {}

local function alive(id)
  local client = id and vim.lsp.get_client_by_id(id)
  if client == nil then return false end
  if type(client.is_stopped) == "function" then
    local ok, stopped = pcall(client.is_stopped, client)
    if ok and stopped then return false end
  end
  return true
end

--- Old Neovim: start (or reuse) the client for this buffer's root and attach it.
function M.attach(bufnr)
  bufnr = (bufnr == nil or bufnr == 0) and vim.api.nvim_get_current_buf() or bufnr
  if vim.bo[bufnr].buftype ~= "" then return nil end
  local root = M.root_dir(vim.api.nvim_buf_get_name(bufnr))
  local id = clients[root]
  if not alive(id) then
    local binary = M.binary()
    if binary == nil then return nil end
    id = vim.lsp.start_client({
      name = "lfc",
      cmd = { binary, "lsp" },
      cmd_env = M.cmd_env(),
      root_dir = root,
      workspace_folders = { { uri = vim.uri_from_fname(root), name = root } },
      capabilities = vim.lsp.protocol.make_client_capabilities(),
    })
    if id == nil then
      notify("lfc: `" .. binary .. " lsp` did not start", vim.log.levels.ERROR)
      return nil
    end
    clients[root] = id
  end
  vim.lsp.buf_attach_client(bufnr, id)
  return id
end

--- The lfc client attached to a buffer.
function M.client(bufnr)
  bufnr = (bufnr == nil or bufnr == 0) and vim.api.nvim_get_current_buf() or bufnr
  if vim.lsp.get_clients then
    return vim.lsp.get_clients({ bufnr = bufnr, name = "lfc" })[1]
  end
  for _, client in pairs(vim.lsp.buf_get_clients(bufnr)) do
    if client.name == "lfc" then return client end
  end
  return nil
end

local function request(client, method, params, handler, bufnr)
  if vim.fn.has("nvim-0.11") == 1 then
    return client:request(method, params, handler, bufnr)
  end
  return client.request(method, params, handler, bufnr)
end

--- Shows the Mermaid text of the current file's state machine (or of STATE, "a.b") in a split.
function M.diagram(state)
  local bufnr = vim.api.nvim_get_current_buf()
  local client = M.client(bufnr)
  if client == nil then
    vim.notify("lfc: no lfc lsp attached to this buffer", vim.log.levels.ERROR)
    return
  end
  local params = { textDocument = { uri = vim.uri_from_bufnr(bufnr) } }
  if state ~= nil and state ~= "" then params.state = state end
  local source = vim.api.nvim_buf_get_name(bufnr)
  request(client, "lfc/stateMachineDiagram", params, function(err, result)
    if err ~= nil then
      vim.notify("lfc: diagram: " .. (err.message or vim.inspect(err)), vim.log.levels.ERROR)
      return
    end
    if type(result) ~= "table" or type(result.mermaid) ~= "string" then
      vim.notify("lfc: the server sent no diagram", vim.log.levels.ERROR)
      return
    end
    M.show_diagram(source, state, result.mermaid)
  end, bufnr)
end

--- Puts `text` into the diagram buffer of `source` (one per file, reused) in a split.
function M.show_diagram(source, state, text)
  local name = "lfc-diagram://" .. vim.fn.fnamemodify(source, ":t") .. ((state and state ~= "") and ("/" .. state) or "")
  local bufnr = vim.fn.bufnr("^" .. vim.fn.escape(name, "\\/.*$^~[]") .. "$")
  if bufnr == -1 then
    bufnr = vim.api.nvim_create_buf(false, true)
    vim.api.nvim_buf_set_name(bufnr, name)
    vim.bo[bufnr].buftype = "nofile"
    vim.bo[bufnr].bufhidden = "hide"
    vim.bo[bufnr].swapfile = false
  end
  vim.bo[bufnr].modifiable = true
  vim.api.nvim_buf_set_lines(bufnr, 0, -1, false, vim.split(text, "\n", { plain = true }))
  vim.bo[bufnr].modifiable = false
  vim.bo[bufnr].filetype = "mermaid"
  local window = vim.fn.bufwinid(bufnr)
  if window == -1 then
    vim.cmd("belowright split")
    vim.api.nvim_win_set_buf(0, bufnr)
  else
    vim.api.nvim_set_current_win(window)
  end
  return bufnr
end

function M.setup_commands()
  vim.api.nvim_create_user_command("LfcDiagram", function(options)
    M.diagram(options.args)
  end, { nargs = "?", desc = "lfc: show the state machine diagram (Mermaid) in a split" })
  require("lfc.explore").setup_command()
  require("lfc.coverage").setup()
end

--- Called from plugin/lfc.lua.
function M.setup()
  M.setup_commands()
  require("lfc.dap").setup_when_available()
  if vim.g.lfc_autostart == false or vim.g.lfc_autostart == 0 then return end
  if vim.fn.has("nvim-0.11") == 1 and vim.lsp.enable then
    vim.lsp.enable("lfc")
    return
  end
  local group = vim.api.nvim_create_augroup("lfc_lsp", { clear = true })
  vim.api.nvim_create_autocmd("FileType", {
    group = group,
    pattern = "lf",
    callback = function(event)
      local ok, err = pcall(M.attach, event.buf)
      if not ok then notify("lfc: " .. tostring(err), vim.log.levels.ERROR) end
    end,
    desc = "lfc: start lfc lsp and attach it",
  })
end

return M
