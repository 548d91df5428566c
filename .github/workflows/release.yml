# On a version tag (v1.2.3): lfc for Linux (x86_64, aarch64), macOS (x86_64, arm64) and
# Windows (x86_64), each as an archive and as the platform's VS Code extension with lfc inside,
# with SHA256SUMS, attached to a GitHub release. Each platform runs scripts/release.sh, the
# same script `.ci/run` runs on every change (there with the debug binary).
name: Release

on:
  push:
    tags: ["v*"]

permissions:
  contents: read

jobs:
  build:
    strategy:
      fail-fast: false
      matrix:
        include:
          - os: ubuntu-22.04
          - os: ubuntu-22.04-arm
          - os: macos-15-intel
          - os: macos-15
          - os: windows-2022
    runs-on: ${{ matrix.os }}
    timeout-minutes: 60
    steps:
      - uses: actions/checkout@v5
      - uses: dtolnay/rust-toolchain@stable
      - uses: actions/setup-node@v5
        with:
          node-version: 20
      - name: Build the archive and the .vsix (scripts/release.sh)
        shell: bash
        run: bash scripts/release.sh --out dist
      - uses: actions/upload-artifact@v6
        with:
          name: lfc-${{ matrix.os }}
          path: dist/*
          if-no-files-found: error

  release:
    needs: build
    runs-on: ubuntu-latest
    permissions:
      contents: write
    steps:
      - uses: actions/download-artifact@v7
        with:
          path: artifacts
      - name: One folder, one SHA256SUMS
        run: |
          mkdir dist
          find artifacts -type f ! -name SHA256SUMS -exec mv {} dist/ \;
          (cd dist && sha256sum -- * > SHA256SUMS)
      - name: Create the release
        env:
          GH_TOKEN: ${{ github.token }}
        run: gh release create "$GITHUB_REF_NAME" dist/* --repo "$GITHUB_REPOSITORY" --title "lfc $GITHUB_REF_NAME" --generate-notes
