" Lingua Franka (.lf). Other plugins claim *.lf too (Lingua Franca, the lf file manager), so the
" content decides: see lua/lfc/ftdetect.lua.
autocmd BufNewFile,BufRead *.lf lua require("lfc.ftdetect").detect()
