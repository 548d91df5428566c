#!/usr/bin/env bash
# The test step of the GitHub Action (action.yml), run when `test` is true or `coverage` is set:
# `lfc test` over the inputs, with coverage written to a file when asked (the book: docs/book/src/reference/coverage.md).
# Exits as lfc does (1 when a test fails or coverage is below fail-under, 2 on bad input).
#   INPUT_PATHS          paths separated by spaces or newlines (default ".")
#   INPUT_LIB_PATH       library folders separated by newlines or ":"
#   INPUT_COVERAGE       "", lcov, cobertura or json
#   INPUT_COVERAGE_OUT   the report's path (default: lfc's, lcov.info / coverage.xml / coverage.json)
#   INPUT_FAIL_UNDER     a percentage of all items, or ""
# Sets the step output `coverage-file` (GITHUB_OUTPUT) to the report written.
set -euo pipefail

read -r -a paths <<< "$(printf '%s' "${INPUT_PATHS:-.}" | tr '\n' ' ')"
[ ${#paths[@]} -gt 0 ] || paths=(.)
args=(test)
while IFS= read -r dir; do
  [ -n "$dir" ] && args+=(--lib-path "$dir")
done < <(printf '%s' "${INPUT_LIB_PATH:-}" | tr ':' '\n')
format="${INPUT_COVERAGE:-}"
out="${INPUT_COVERAGE_OUT:-}"
case "$format" in
  "") ;;
  lcov) out="${out:-lcov.info}" ;;
  cobertura) out="${out:-coverage.xml}" ;;
  json) out="${out:-coverage.json}" ;;
  *) echo "::error title=lfc action::coverage must be lcov, cobertura or json, not '$format'"; exit 2 ;;
esac
if [ -n "$format" ]; then
  args+=("--coverage=$format" --coverage-out "$out")
  [ -n "${INPUT_FAIL_UNDER:-}" ] && args+=(--fail-under "$INPUT_FAIL_UNDER")
elif [ -n "${INPUT_FAIL_UNDER:-}" ]; then
  echo "::error title=lfc action::fail-under needs coverage (lcov, cobertura or json)"
  exit 2
fi
code=0
"${LFC:-lfc}" "${args[@]}" "${paths[@]}" || code=$?
if [ -n "$format" ] && [ -f "$out" ] && [ -n "${GITHUB_OUTPUT:-}" ]; then
  echo "coverage-file=$out" >> "$GITHUB_OUTPUT"
fi
exit "$code"
