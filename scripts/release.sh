#!/usr/bin/env bash
# Builds this machine's release artefacts the way .github/workflows/release.yml builds each
# platform's: the lfc archive (the binary, README, licence), its platform .vsix with lfc
# inside, and SHA256SUMS, in dist/ (or OUT).
#
#   bash scripts/release.sh [--binary PATH] [--out DIR]
#
# Without --binary, lfc is built with `cargo build --release --locked`. `.ci/run` passes the
# debug binary it already built, so that CI tests every packaging step without a second
# (release) compile; the release workflow builds for real.
set -euo pipefail
repo="$(cd "$(dirname "$0")/.." && pwd)"
binary=""
out="$repo/dist"
while [ $# -gt 0 ]; do
  case "$1" in
    --binary) binary="${2:?--binary needs a path}"; shift 2 ;;
    --out) out="${2:?--out needs a folder}"; shift 2 ;;
    *) echo "release.sh: unknown argument '$1' (usage: release.sh [--binary PATH] [--out DIR])" >&2; exit 2 ;;
  esac
done

# This machine's Rust triple and VS Code platform.
triple="$(rustc -vV | sed -n 's/^host: //p')"
case "$triple" in
  x86_64-unknown-linux-gnu) platform=linux-x64 ;;
  aarch64-unknown-linux-gnu) platform=linux-arm64 ;;
  x86_64-apple-darwin) platform=darwin-x64 ;;
  aarch64-apple-darwin) platform=darwin-arm64 ;;
  x86_64-pc-windows-msvc) platform=win32-x64 ;;
  *) echo "release.sh: no VS Code platform for $triple" >&2; exit 2 ;;
esac
exe=lfc
case "$platform" in win32-*) exe=lfc.exe ;; esac

if [ -z "$binary" ]; then
  (cd "$repo" && cargo build --release --locked -p lfc)
  binary="${CARGO_TARGET_DIR:-$repo/target}/release/$exe"
fi
[ -x "$binary" ] || { echo "release.sh: no lfc binary at $binary" >&2; exit 2; }
binary="$(cd "$(dirname "$binary")" && pwd)/$(basename "$binary")"
version="$("$binary" --version | awk '{print $2}')"
[ -n "$version" ] || { echo "release.sh: $binary --version printed no version" >&2; exit 2; }

# Everything is made in a scratch folder and moved into OUT at the end: a failed run leaves
# no half-written artefact behind.
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
name="lfc-$version-$triple"
mkdir -p "$scratch/$name"
cp "$binary" "$scratch/$name/$exe"
cp "$repo/README.md" "$scratch/$name/"
cp "$repo/editors/vscode/LICENSE" "$scratch/$name/LICENSE"
case "$platform" in
  win32-*)
    # Git Bash on Windows runners has 7-Zip, not always zip.
    if command -v zip >/dev/null 2>&1; then (cd "$scratch" && zip -qr "$name.zip" "$name")
    else (cd "$scratch" && 7z a -bd -tzip "$name.zip" "$name" >/dev/null); fi
    archive="$name.zip" ;;
  *) tar -C "$scratch" -czf "$scratch/$name.tar.gz" "$name" ; archive="$name.tar.gz" ;;
esac

(cd "$repo/editors/vscode" && npm ci --no-audit --no-fund --loglevel=error >/dev/null \
  && bash scripts/package-platform.sh "$platform" "$binary" >/dev/null)
mv "$repo/editors/vscode/lfc-$platform.vsix" "$scratch/lfc-$version-$platform.vsix"

(cd "$scratch" && sha256sum "$archive" "lfc-$version-$platform.vsix" > SHA256SUMS)
mkdir -p "$out"
for file in "$archive" "lfc-$version-$platform.vsix" SHA256SUMS; do
  mv "$scratch/$file" "$out/$file"
done
echo "release.sh: wrote $out/$archive, $out/lfc-$version-$platform.vsix and $out/SHA256SUMS"
