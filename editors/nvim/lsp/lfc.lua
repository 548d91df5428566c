-- Server config for Neovim >= 0.11 (`vim.lsp.enable("lfc")`, which plugin/lfc.lua calls).
-- Override with vim.lsp.config("lfc", { ... }) as usual.
local lfc = require("lfc")

return {
  cmd = function(dispatchers, config)
    local binary = lfc.binary() or "lfc"
    return vim.lsp.rpc.start({ binary, "lsp" }, dispatchers, {
      cwd = config and config.root_dir or nil,
      env = lfc.cmd_env(),
    })
  end,
  filetypes = { "lf" },
  root_dir = function(bufnr, on_dir)
    on_dir(lfc.root_dir(vim.api.nvim_buf_get_name(bufnr)))
  end,
}
