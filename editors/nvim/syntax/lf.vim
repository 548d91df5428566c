" Vim syntax file
" Language:    Lingua Franka (.lf), Franka robot state machines
" Maintainer:  the lfc project
" Written for lfc from the spec (§2 lexical structure); Lua is embedded in entry/exit/action
" script blocks. A script block @{ … }@ ends at the first }@ whatever it holds.

if exists("b:current_syntax")
  finish
endif

let s:cpo_save = &cpo
set cpo&vim

syn case match

" Lua for the script blocks of entry, exit and action.
syn include @lfLua syntax/lua.vim
unlet! b:current_syntax
syn case match

" Comments: `--` to the end of the line, but `-->` is the first-child marker (§2.4).
syn keyword lfTodo contained TODO FIXME XXX NOTE
syn match lfComment "--\(>\)\@!.*$" contains=lfTodo,@Spell
syn match lfFirstChild "-->"

" Strings (one line) and escapes.
syn match lfEscape contained +\\["\\ntr]+
syn match lfEscapeError contained +\\[^"\\ntr]+
syn region lfString start=+"+ skip=+\\\\\|\\"+ end=+"+ end=+$+ oneline contains=lfEscape,lfEscapeError

" Numbers (§2.7): 1 1.5 60. 2.5e-3 1E6; 0x1F, 3px and .5 are errors.
syn match lfNumberError "\<\d[[:alnum:]_.]*"
syn match lfNumberError "\%([[:alnum:]_.]\)\@<!\.\d[[:alnum:]_]*"
syn match lfNumber "\<\d\+\%(\.\%(\.\)\@!\d*\)\=\%([eE][-+]\=\d\+\)\=\%([[:alnum:]_]\|\.\%(\.\)\@!\)\@!"

" Words.
syn keyword lfStructure port barrier where clientData
syn keyword lfTypeDeclaration parameterType resultType variableType
syn keyword lfType int float string bool
syn keyword lfBoolean true false
syn keyword lfNil nil
syn keyword lfLogical and or not
syn keyword lfBuiltin child service
syn keyword lfVariable parameter result variable parent

syn match lfOperator "->\|<-\|==\|\~=\|<=\|>=\|\.\.\|[<>+*/%#]"
syn match lfOperator "-\%([->]\)\@!"

" State definitions: NAME { and NAME <- TARGET.
syn match lfStateName "\<\h\w*\ze\s*\%({\|<-\)" contains=NONE
syn match lfTransition "->\s*\zs\h\w*"
syn match lfLinkTarget "<-\s*\zs\h\w*\ze\s*{"
syn match lfPortName "\%(\<port\s\+\)\@<=\h\w*"
syn match lfBarrierName "\%(\<barrier\s\+\)\@<=\h\w*"
syn match lfKey "\<\h\w*\ze\s*:"
syn match lfMember "\%(\.\.\)\@2<!\%(\.\)\@1<=\s*\h\w*"

" Script blocks. A plain one is a string (clientData, where values); after entry, exit and an
" action condition it is Lua.
syn region lfScript matchgroup=lfScriptDelimiter start="@{" end="}@" keepend
syn region lfLuaScript matchgroup=lfScriptDelimiter start="@{" end="}@" keepend contained contains=@lfLua
syn region lfEntryExit matchgroup=lfScriptKeyword start="\%(\<port\s\+\)\@<!\<\%(entry\|exit\)\>\%(\s*:\)\@!" end="\%(}@\)\@2<=\|\ze[^ \t@]" contains=lfLuaScript,lfComment
syn region lfAction matchgroup=lfScriptKeyword start="\%(\<port\s\+\)\@<!\<action\>\%(\s*:\)\@!" end="\%(}@\)\@2<=\|\ze}" contains=lfLuaScript,lfString,lfNumber,lfNumberError,lfBoolean,lfNil,lfLogical,lfBuiltin,lfVariable,lfOperator,lfMember,lfComment,lfFirstChild

syn sync minlines=200

hi def link lfComment          Comment
hi def link lfTodo             Todo
hi def link lfFirstChild       Special
hi def link lfString           String
hi def link lfEscape           SpecialChar
hi def link lfEscapeError      Error
hi def link lfNumber           Number
hi def link lfNumberError      Error
hi def link lfStructure        Keyword
hi def link lfTypeDeclaration  Keyword
hi def link lfScriptKeyword    Keyword
hi def link lfType             Type
hi def link lfBoolean          Boolean
hi def link lfNil              Constant
hi def link lfLogical          Operator
hi def link lfBuiltin          Function
hi def link lfVariable         Identifier
hi def link lfOperator         Operator
hi def link lfStateName        Structure
hi def link lfTransition       Structure
hi def link lfLinkTarget       Type
hi def link lfPortName         Function
hi def link lfBarrierName      Structure
hi def link lfKey              Identifier
hi def link lfMember           Identifier
hi def link lfScript           String
hi def link lfScriptDelimiter  Delimiter

let b:current_syntax = "lf"

let &cpo = s:cpo_save
unlet s:cpo_save
