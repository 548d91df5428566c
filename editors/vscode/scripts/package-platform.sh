#!/usr/bin/env bash
# Packages the extension for one VS Code platform with an lfc binary for that platform inside
# (bin/lfc, or bin/lfc.exe for Windows), as `vsce package --target` wants it:
#   bash scripts/package-platform.sh TARGET [LFC_BINARY]
# TARGET is a VS Code platform: linux-x64, linux-arm64, darwin-x64, darwin-arm64, win32-x64,
# win32-arm64, alpine-x64. Without LFC_BINARY, lfc is built with cargo for the matching Rust
# target (the target must be installed: `rustup target add …`; cross-linking is up to you).
# Writes lfc-TARGET.vsix in this folder.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
repo="$(cd "$here/../.." && pwd)"
target="${1:?usage: package-platform.sh TARGET [LFC_BINARY]}"
case "$target" in
  linux-x64) triple=x86_64-unknown-linux-gnu ;;
  linux-arm64) triple=aarch64-unknown-linux-gnu ;;
  alpine-x64) triple=x86_64-unknown-linux-musl ;;
  darwin-x64) triple=x86_64-apple-darwin ;;
  darwin-arm64) triple=aarch64-apple-darwin ;;
  win32-x64) triple=x86_64-pc-windows-msvc ;;
  win32-arm64) triple=aarch64-pc-windows-msvc ;;
  *) echo "package-platform.sh: unknown VS Code target '$target'" >&2; exit 2 ;;
esac
exe=lfc
case "$target" in win32-*) exe=lfc.exe ;; esac

binary="${2:-}"
if [ -z "$binary" ]; then
  (cd "$repo" && cargo build --release --locked -p lfc --target "$triple")
  binary="${CARGO_TARGET_DIR:-$repo/target}/$triple/release/$exe"
fi
[ -f "$binary" ] || { echo "package-platform.sh: no lfc binary at $binary" >&2; exit 2; }

cd "$here"
node scripts/build.mjs --production
LFC_BIN="$binary" LFC_BIN_NAME="$exe" node scripts/bundle-lfc.mjs
npx vsce package --no-dependencies --allow-missing-repository --target "$target" -o "lfc-$target.vsix"
rm -rf bin
echo "package-platform.sh: wrote $here/lfc-$target.vsix with $binary as bin/$exe"
