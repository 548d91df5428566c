-- Filetype detection for *.lf by content. Lingua Franka files are one root state:
-- the first token after comments is a name followed by `{` or `<-` (spec §3.1).
local M = {}

local function first_code(lines)
  local in_text = {}
  for _, line in ipairs(lines) do
    local text = line:gsub("^\239\187\191", "") -- UTF-8 BOM
    text = text:gsub("%-%-[^>].*$", ""):gsub("%-%-$", "")
    if text:match("%S") then
      table.insert(in_text, text)
      if #in_text >= 2 then break end
    end
  end
  return table.concat(in_text, " ")
end

--- "lf" when the lines look like Lingua Franka, false when they look like something else,
--- nil when there is nothing to judge (an empty or comment-only file).
function M.classify(lines)
  local code = first_code(lines)
  if code == "" then return nil end
  if code:match("^%s*[%a][%w_]*%s*{") or code:match("^%s*[%a][%w_]*%s*<%-") then return "lf" end
  -- a root name alone on its line, its `{` on the next one
  if code:match("^%s*[%a][%w_]*%s+{") then return "lf" end
  return false
end

function M.detect()
  local buf = vim.api.nvim_get_current_buf()
  local lines = vim.api.nvim_buf_get_lines(buf, 0, 50, false)
  local verdict = M.classify(lines)
  if verdict == "lf" then
    vim.bo[buf].filetype = "lf"
    -- A plugin whose *.lf autocommand runs after this one may set its filetype anyway; the
    -- content has the last word once all BufRead autocommands are done.
    vim.schedule(function()
      if vim.api.nvim_buf_is_valid(buf) and vim.bo[buf].filetype ~= "lf" then
        vim.bo[buf].filetype = "lf"
      end
    end)
  elseif verdict == nil and vim.bo[buf].filetype == "" then
    vim.bo[buf].filetype = "lf"
  end
end

return M
