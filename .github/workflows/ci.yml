# The repository's own CI: the whole test suite, `.ci/run`, on pushes to main and on pull
# requests. `.ci/run` installs the Debian, PyPI and crates.io tools its tests need.
name: CI

on:
  push:
    branches: [main]
  pull_request:

permissions:
  contents: read

jobs:
  test:
    runs-on: ubuntu-latest
    timeout-minutes: 90
    steps:
      - uses: actions/checkout@v5
      - uses: dtolnay/rust-toolchain@stable
        with:
          components: rustfmt, clippy
      - name: The whole test suite
        run: bash .ci/run
        env:
          CI: "true"
