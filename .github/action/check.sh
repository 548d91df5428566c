#!/usr/bin/env bash
# The check step of the GitHub Action (action.yml): `lfc check --format github` over the inputs,
# so that every diagnostic becomes an annotation. Exits as lfc does (1 on errors, or on warnings
# with deny-warnings).
#   INPUT_PATHS          paths separated by spaces or newlines (default ".")
#   INPUT_LIB_PATH       library folders separated by newlines or ":"
#   INPUT_DENY_WARNINGS  "true" to fail on warnings
set -euo pipefail

read -r -a paths <<< "$(printf '%s' "${INPUT_PATHS:-.}" | tr '\n' ' ')"
[ ${#paths[@]} -gt 0 ] || paths=(.)
args=(check --format github)
while IFS= read -r dir; do
  [ -n "$dir" ] && args+=(--lib-path "$dir")
done < <(printf '%s' "${INPUT_LIB_PATH:-}" | tr ':' '\n')
case "${INPUT_DENY_WARNINGS:-false}" in
  true | True | TRUE | 1) args+=(--deny-warnings) ;;
  false | False | FALSE | 0 | "") ;;
  *) echo "::error title=lfc action::deny-warnings must be true or false, not '$INPUT_DENY_WARNINGS'"; exit 2 ;;
esac
exec "${LFC:-lfc}" "${args[@]}" "${paths[@]}"
