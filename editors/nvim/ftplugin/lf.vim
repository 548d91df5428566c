" Lingua Franka buffer settings.
if exists("b:did_ftplugin")
  finish
endif
let b:did_ftplugin = 1

setlocal commentstring=--\ %s
setlocal comments=:--
setlocal iskeyword=@,48-57,_
setlocal shiftwidth=2 softtabstop=2 expandtab

