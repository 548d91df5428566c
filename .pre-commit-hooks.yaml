# pre-commit hooks (https://pre-commit.com). They run the `lfc` on PATH: install it first with
# `cargo install --locked --path crates/lfc` (or from a tag of this repository).
- id: lfc-check
  name: lfc check
  description: Check Lingua Franka files with lfc (links resolve in their bundle and workspace).
  entry: lfc check --format short --quiet
  language: system
  files: \.lf$
  require_serial: true
- id: lfc-fmt
  name: lfc fmt
  description: Format Lingua Franka files in place with lfc's canonical style.
  entry: lfc fmt
  language: system
  files: \.lf$
