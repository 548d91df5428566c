#!/usr/bin/env bash
# Tests of the CI integrations with the real tools (run by .ci/run, which installs them):
#   - .github/workflows/*.yml: actionlint;
#   - action.yml: actionlint on the documented workflows using it, then its run steps (check,
#     and test with coverage) with the environment
#     GitHub gives them (GITHUB_ACTION_PATH, INPUT_*, GITHUB_PATH), against a stand-in cargo;
#   - .pre-commit-hooks.yaml: `pre-commit try-repo` on a temporary repository with a good and a
#     bad .lf file.
# Needs LFC_BIN (the lfc binary to test). Prints "N passed, N failed" last.
set -uo pipefail
repo="$(cd "$(dirname "$0")/.." && pwd)"
: "${LFC_BIN:?set LFC_BIN to the lfc binary}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
passed=0
failed=0
ok() { passed=$((passed + 1)); echo "ok   $1"; }
bad() { failed=$((failed + 1)); echo "FAIL $1"; [ $# -gt 1 ] && printf '%s\n' "$2" | sed 's/^/     /'; }
has() { grep -qF -- "$2" <<< "$1"; }

for tool in actionlint pre-commit git; do
  command -v "$tool" > /dev/null || { echo "FAIL $tool is not installed (.ci/run installs it)"; echo "0 passed, 1 failed"; exit 1; }
done

# --- action.yml ---------------------------------------------------------------------------
lint="$work/lint"
mkdir -p "$lint/.github/workflows"
git -C "$lint" init -q
cp "$repo/action.yml" "$lint/"
sed 's|uses: OWNER/lfc@main|uses: ./|' "$repo/docs/ci/lfc-check.yml" > "$lint/.github/workflows/lfc-check.yml"
sed 's|uses: OWNER/lfc@main|uses: ./|' "$repo/docs/ci/lfc-coverage.yml" > "$lint/.github/workflows/lfc-coverage.yml"
if out="$(cd "$lint" && actionlint -no-color 2>&1)"; then ok "actionlint: action.yml and the documented workflows"
else bad "actionlint: action.yml and the documented workflows" "$out"; fi
# actionlint really reads the local action: an input it does not declare is an error.
sed 's|deny-warnings: "true"|deny-warning: "true"|' "$lint/.github/workflows/lfc-check.yml" > "$lint/.github/workflows/typo.yml"
if out="$(cd "$lint" && actionlint -no-color .github/workflows/typo.yml 2>&1)"; then bad "actionlint refuses an unknown input" "$out"
elif has "$out" "deny-warning"; then ok "actionlint refuses an unknown input"
else bad "actionlint refuses an unknown input" "$out"; fi
# The repository's own workflows (.github/workflows/).
if out="$(cd "$repo" && actionlint -no-color .github/workflows/*.yml 2>&1)"; then ok "actionlint: .github/workflows"
else bad "actionlint: .github/workflows" "$out"; fi
# A stand-in for cargo records its arguments and "installs" the lfc under test.
fake="$work/fakebin"
mkdir -p "$fake"
cat > "$fake/cargo" <<FAKE
#!/usr/bin/env bash
echo "cargo \$*" >> "$work/cargo.log"
root=""; while [ \$# -gt 0 ]; do [ "\$1" = --root ] && root="\$2"; shift; done
mkdir -p "\$root/bin" && cp "$LFC_BIN" "\$root/bin/lfc"
FAKE
chmod +x "$fake/cargo"
action_env() {
  env PATH="$fake:$PATH" GITHUB_ACTION_PATH="$repo" GITHUB_PATH="$work/github_path" \
    LFC_ACTION_ROOT="$work/cache" LFC_ACTION_REPOSITORY="franka/lfc" "$@"
}
out="$(action_env INPUT_VERSION= bash "$repo/.github/action/install.sh" 2>&1)"
if has "$(cat "$work/cargo.log" 2>/dev/null)" "install --locked --root $work/cache --path $repo/crates/lfc" \
  && has "$(cat "$work/github_path")" "$work/cache/bin" && has "$out" "lfc "; then ok "install.sh: builds the action's own source, adds it to GITHUB_PATH"
else bad "install.sh: builds the action's own source, adds it to GITHUB_PATH" "$out"; fi
out="$(action_env INPUT_VERSION= bash "$repo/.github/action/install.sh" 2>&1)"
if has "$out" "lfc from the cache" && [ "$(wc -l < "$work/cargo.log")" -eq 1 ]; then ok "install.sh: a cached lfc is reused"
else bad "install.sh: a cached lfc is reused" "$out"; fi
out="$(action_env INPUT_VERSION=v0.2.0 bash "$repo/.github/action/install.sh" 2>&1)"
if has "$(tail -n 1 "$work/cargo.log")" "--git https://github.com/franka/lfc --rev v0.2.0 lfc"; then ok "install.sh: a version installs that ref"
else bad "install.sh: a version installs that ref" "$out"; fi
check() { action_env LFC="$LFC_BIN" "$@" bash "$repo/.github/action/check.sh"; }
out="$(cd "$repo" && check INPUT_PATHS="examples" INPUT_LIB_PATH= INPUT_DENY_WARNINGS=false 2>&1)"; code=$?
if [ $code -eq 0 ]; then ok "check.sh: the examples pass"; else bad "check.sh: the examples pass" "$out"; fi
bundle="$work/ws/app"
mkdir -p "$bundle/sources"
echo '{ "version": "1.0" }' > "$bundle/manifest.json"
printf 'app {\n  port Success child("w").port("done")\n  --> w <- wait {\n    port done -> nowhere\n  }\n}\n' > "$bundle/sources/app.lf"
out="$(cd "$work" && check INPUT_PATHS="ws/app
ws" INPUT_LIB_PATH="$repo/examples:$work/none" INPUT_DENY_WARNINGS=true 2>&1)"; code=$?
if [ $code -eq 1 ] && has "$out" "::error file=ws/app/sources/app.lf,line=4" && has "$out" "title=LF1006"; then ok "check.sh: errors become annotations and fail the step"
else bad "check.sh: errors become annotations and fail the step (exit $code)" "$out"; fi
out="$(cd "$work" && check INPUT_PATHS=ws INPUT_DENY_WARNINGS=maybe 2>&1)"; code=$?
if [ $code -eq 2 ] && has "$out" "deny-warnings must be true or false"; then ok "check.sh: a bad deny-warnings is refused"
else bad "check.sh: a bad deny-warnings is refused" "$out"; fi
# test.sh: the tests with coverage, the report and the step output.
test_step() { action_env LFC="$LFC_BIN" GITHUB_OUTPUT="$work/github_output" "$@" bash "$repo/.github/action/test.sh"; }
out="$(cd "$repo" && test_step INPUT_PATHS=examples INPUT_LIB_PATH= INPUT_COVERAGE=lcov INPUT_COVERAGE_OUT="$work/lcov.info" INPUT_FAIL_UNDER=90 2>&1)"; code=$?
if [ $code -eq 0 ] && has "$out" "12 passed" && has "$(cat "$work/lcov.info" 2>/dev/null)" "SF:examples/pick_and_place/sources/pick_and_place.lf" \
  && has "$(cat "$work/github_output" 2>/dev/null)" "coverage-file=$work/lcov.info"; then ok "test.sh: the tests run, the LCOV report is written and named in the step output"
else bad "test.sh: the tests run, the LCOV report is written and named in the step output (exit $code)" "$out"; fi
out="$(cd "$work" && test_step INPUT_PATHS="$repo/examples" INPUT_COVERAGE=cobertura INPUT_COVERAGE_OUT= INPUT_FAIL_UNDER=100 2>&1)"; code=$?
if [ $code -eq 1 ] && has "$out" "below --fail-under 100" && has "$(cat "$work/coverage.xml" 2>/dev/null)" "<coverage "; then ok "test.sh: below fail-under fails the step, the Cobertura report is still written"
else bad "test.sh: below fail-under fails the step, the Cobertura report is still written (exit $code)" "$out"; fi
out="$(cd "$work" && test_step INPUT_PATHS=ws INPUT_COVERAGE=html 2>&1)"; code=$?
if [ $code -eq 2 ] && has "$out" "coverage must be lcov, cobertura or json"; then ok "test.sh: an unknown coverage format is refused"
else bad "test.sh: an unknown coverage format is refused" "$out"; fi

# --- pre-commit ---------------------------------------------------------------------------
hooks="$work/hooks"
mkdir -p "$hooks"
git -C "$hooks" init -q
cp "$repo/.pre-commit-hooks.yaml" "$hooks/"
git -C "$hooks" add . && git -C "$hooks" -c user.email=ci@lfc -c user.name=ci commit -qm hooks
project="$work/project"
mkdir -p "$project"
git -C "$project" init -q
printf 'good {\n  port Success true\n}\n' > "$project/good.lf"
printf 'bad {\n  port Success true -> nowhere\n}\n' > "$project/bad.lf"
printf 'messy   {\n port Success    true\n}\n' > "$project/messy.lf"
git -C "$project" add .
export PRE_COMMIT_HOME="$work/pre-commit-home"
try() { (cd "$project" && env PATH="$(dirname "$LFC_BIN"):$PATH" pre-commit try-repo "$hooks" "$@" 2>&1); }
out="$(try lfc-check --files good.lf)"; code=$?
if [ $code -eq 0 ] && has "$out" "Passed"; then ok "pre-commit lfc-check passes a good file"; else bad "pre-commit lfc-check passes a good file" "$out"; fi
out="$(try lfc-check --files good.lf bad.lf)"; code=$?
if [ $code -ne 0 ] && has "$out" "Failed" && has "$out" "bad.lf:2:24: error[LF1006]"; then ok "pre-commit lfc-check fails on the bad file and shows the diagnostic"
else bad "pre-commit lfc-check fails on the bad file and shows the diagnostic" "$out"; fi
out="$(try lfc-fmt --files messy.lf)"; code=$?
if [ $code -ne 0 ] && has "$out" "files were modified by this hook" && [ "$(cat "$project/messy.lf")" = "$(printf 'messy {\n  port Success true\n}')" ]; then ok "pre-commit lfc-fmt formats a file"
else bad "pre-commit lfc-fmt formats a file" "$out"; fi

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
