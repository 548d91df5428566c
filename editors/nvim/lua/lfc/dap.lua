-- nvim-dap integration: when nvim-dap is installed, registers the adapter `dap.adapters.lf`
-- (`lfc dap`, the binary found like the language server's) and default `dap.configurations.lf`.
-- Without nvim-dap nothing happens. What the user set already is never replaced.
--
-- Settings: vim.g.lfc_dap = false to register nothing; vim.g.lfc_path / vim.g.lfc_library_path
-- as for the language server.
local M = {}

--- The adapter table for a configuration: `lfc dap` in the workspace root of the machine to
--- debug, with LFC_LIB_PATH from g:lfc_library_path. nil when there is no lfc (lfc.binary()
--- has told the user how to fix it).
function M.executable(config)
  local lfc = require("lfc")
  local binary = lfc.binary()
  if binary == nil then return nil end
  local program = config and config.program
  local file = (type(program) == "string" and not program:find("${", 1, true)) and program
    or vim.api.nvim_buf_get_name(0)
  local options = { cwd = lfc.root_dir(file) }
  local extra = lfc.cmd_env()
  if extra ~= nil then
    -- nvim-dap hands `env` to the process as its whole environment: keep the inherited one.
    options.env = vim.tbl_extend("force", vim.fn.environ(), extra)
  end
  return { type = "executable", command = binary, args = { "dap" }, options = options }
end

--- dap.adapters.lf: resolved when a session starts, so a later g:lfc_path counts.
function M.adapter(callback, config)
  local adapter = M.executable(config)
  if adapter ~= nil then callback(adapter) end
end

--- The default configurations: the current file, and the current file in a world (asked for).
function M.configurations()
  return {
    {
      type = "lf",
      request = "launch",
      name = "Debug this state machine (lfc)",
      program = "${file}",
    },
    {
      type = "lf",
      request = "launch",
      name = "Debug this state machine in a world file (lfc)",
      program = "${file}",
      world = function()
        return vim.fn.input("World file (TOML): ", "", "file")
      end,
    },
  }
end

--- Registers the adapter and the configurations when nvim-dap can be required. Returns true
--- when nvim-dap is there (whether or not the user had set them already).
function M.setup()
  if vim.g.lfc_dap == false or vim.g.lfc_dap == 0 then return false end
  local ok, dap = pcall(require, "dap")
  if not ok or type(dap) ~= "table" then return false end
  dap.adapters = dap.adapters or {}
  dap.configurations = dap.configurations or {}
  if dap.adapters.lf == nil then dap.adapters.lf = M.adapter end
  if dap.configurations.lf == nil then dap.configurations.lf = M.configurations() end
  return true
end

--- Called from lfc.setup(): now, and again for the first `lf` buffer, so that an nvim-dap that
--- is loaded after this plugin (lazy loading) is found too.
function M.setup_when_available()
  if M.setup() then return end
  local group = vim.api.nvim_create_augroup("lfc_dap", { clear = true })
  vim.api.nvim_create_autocmd("FileType", {
    group = group,
    pattern = "lf",
    callback = function()
      return M.setup() -- true: done, the autocommand is deleted
    end,
    desc = "lfc: register the nvim-dap adapter once nvim-dap is there",
  })
end

return M
