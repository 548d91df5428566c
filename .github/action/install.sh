#!/usr/bin/env bash
# Installs lfc for the GitHub Action (action.yml) into $LFC_ACTION_ROOT (cached between runs) and
# puts it on the PATH of later steps through $GITHUB_PATH.
#   INPUT_VERSION          a tag or commit of this repository; empty: the action's own source
#   GITHUB_ACTION_PATH     the action's checkout (set by GitHub)
#   LFC_ACTION_REPOSITORY  owner/name of the action's repository (github.action_repository)
set -euo pipefail
: "${LFC_ACTION_ROOT:?}" "${GITHUB_ACTION_PATH:?}" "${GITHUB_PATH:?}"

version="${INPUT_VERSION:-}"
wanted="${version:-source:$(git -C "$GITHUB_ACTION_PATH" rev-parse HEAD 2>/dev/null || echo local)}"
stamp="$LFC_ACTION_ROOT/installed-version"

if [ -x "$LFC_ACTION_ROOT/bin/lfc" ] && [ "$(cat "$stamp" 2>/dev/null)" = "$wanted" ]; then
  echo "lfc from the cache ($wanted)"
else
  if [ -z "$version" ]; then
    cargo install --locked --root "$LFC_ACTION_ROOT" --path "$GITHUB_ACTION_PATH/crates/lfc"
  else
    repository="${LFC_ACTION_REPOSITORY:?set LFC_ACTION_REPOSITORY to owner/name}"
    cargo install --locked --root "$LFC_ACTION_ROOT" \
      --git "${GITHUB_SERVER_URL:-https://github.com}/$repository" --rev "$version" lfc
  fi
  printf '%s\n' "$wanted" > "$stamp"
fi
echo "$LFC_ACTION_ROOT/bin" >> "$GITHUB_PATH"
"$LFC_ACTION_ROOT/bin/lfc" --version
