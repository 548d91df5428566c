# A workflow that checks the .lf files, runs the apps' tests with coverage and uploads the LCOV
# report to Codecov (and keeps it as an artifact). Copy it to .github/workflows/lfc-coverage.yml
# and replace OWNER/lfc@main with this repository and the tag or commit you want. Codecov needs
# the CODECOV_TOKEN secret for private repositories.
name: lfc coverage
on:
  pull_request:
  push:
    branches: [main]
permissions:
  contents: read
jobs:
  lfc-coverage:
    runs-on: ubuntu-latest
    steps:
      - uses: actions/checkout@v5
      - id: lfc
        uses: OWNER/lfc@main
        with:
          paths: .
          coverage: lcov
          fail-under: "80"
      - uses: codecov/codecov-action@v5
        with:
          files: ${{ steps.lfc.outputs.coverage-file }}
          token: ${{ secrets.CODECOV_TOKEN }}
      - uses: actions/upload-artifact@v6
        with:
          name: lfc-coverage
          path: ${{ steps.lfc.outputs.coverage-file }}
