-- The headless Neovim tests' reporting: one "ok - …" / "not ok - …: detail" line per check,
-- "N passed, N failed" at the end, and Neovim's exit code (non-zero on a failure). Loaded by
-- each test file with `dofile(here .. "/tap.lua")`.
local M = { passed = 0, failed = 0 }

function M.out(text)
  io.stdout:write(text .. "\n")
end

function M.check(name, ok, detail)
  if ok then
    M.passed = M.passed + 1
    M.out("ok - " .. name)
  else
    M.failed = M.failed + 1
    M.out("not ok - " .. name .. (detail and (": " .. detail) or ""))
  end
  return ok
end

function M.finish()
  M.out(("%d passed, %d failed"):format(M.passed, M.failed))
  if M.failed > 0 then vim.cmd("cquit 1") else vim.cmd("qall!") end
end

return M
