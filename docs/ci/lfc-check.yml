# A workflow that checks every .lf file of the repository on each pull request; diagnostics appear
# as annotations on the changed lines. Copy it to .github/workflows/lfc-check.yml and replace
# OWNER/lfc@main with this repository and the tag or commit you want.
name: lfc check
on:
  pull_request:
  push:
    branches: [main]
permissions:
  contents: read
jobs:
  lfc-check:
    runs-on: ubuntu-latest
    steps:
      - uses: actions/checkout@v5
      - uses: OWNER/lfc@main
        with:
          paths: .
          lib-path: vendor/franka-libraries
          deny-warnings: "true"
