-- lfc: Lingua Franka support (language server `lfc lsp`, :LfcDiagram). See lua/lfc/init.lua.
if vim.g.loaded_lfc then return end
vim.g.loaded_lfc = true
if vim.fn.has("nvim-0.7") == 0 then
  vim.notify("lfc: needs Neovim 0.7 or newer", vim.log.levels.WARN)
  return
end
require("lfc").setup()
