name: lfc check
description: >-
  Check Lingua Franka (.lf) files, bundles and workspaces with lfc; every problem becomes an
  annotation on the pull request. Optionally runs the apps' tests and writes their coverage.
branding:
  icon: check-circle
  color: blue
inputs:
  paths:
    description: Files, bundle folders and workspace folders to check, separated by spaces or newlines.
    required: false
    default: "."
  lib-path:
    description: Library folders to resolve links in, separated by newlines or `:`.
    required: false
    default: ""
  deny-warnings:
    description: Fail the step on warnings too ("true" or "false").
    required: false
    default: "false"
  test:
    description: Also run the apps' tests (`lfc test` over the same paths) after the check ("true" or "false").
    required: false
    default: "false"
  coverage:
    description: >-
      Run the tests with coverage and write it in this format: lcov, cobertura or json (empty: no
      coverage). Implies `test`.
    required: false
    default: ""
  coverage-out:
    description: The coverage report's path (default lcov.info, coverage.xml or coverage.json).
    required: false
    default: ""
  fail-under:
    description: Fail the step when the coverage of all items is below this percentage (needs coverage).
    required: false
    default: ""
  version:
    description: >-
      The lfc to install: a tag or commit of this repository. Empty means the source this action
      was taken from (the ref in `uses: …@ref`).
    required: false
    default: ""
outputs:
  coverage-file:
    description: The coverage report written (empty without coverage).
    value: ${{ steps.test.outputs.coverage-file }}
runs:
  using: composite
  steps:
    - name: Cache lfc
      uses: actions/cache@v5
      with:
        path: ${{ runner.temp }}/lfc-action
        key: lfc-${{ runner.os }}-${{ runner.arch }}-${{ inputs.version || github.action_ref || 'local' }}
    - name: Install lfc
      shell: bash
      run: bash "$GITHUB_ACTION_PATH/.github/action/install.sh"
      env:
        INPUT_VERSION: ${{ inputs.version }}
        LFC_ACTION_ROOT: ${{ runner.temp }}/lfc-action
        LFC_ACTION_REPOSITORY: ${{ github.action_repository }}
    - name: lfc check
      shell: bash
      run: bash "$GITHUB_ACTION_PATH/.github/action/check.sh"
      env:
        INPUT_PATHS: ${{ inputs.paths }}
        INPUT_LIB_PATH: ${{ inputs.lib-path }}
        INPUT_DENY_WARNINGS: ${{ inputs.deny-warnings }}
    - name: lfc test
      id: test
      if: inputs.test == 'true' || inputs.coverage != ''
      shell: bash
      run: bash "$GITHUB_ACTION_PATH/.github/action/test.sh"
      env:
        INPUT_PATHS: ${{ inputs.paths }}
        INPUT_LIB_PATH: ${{ inputs.lib-path }}
        INPUT_COVERAGE: ${{ inputs.coverage }}
        INPUT_COVERAGE_OUT: ${{ inputs.coverage-out }}
        INPUT_FAIL_UNDER: ${{ inputs.fail-under }}
