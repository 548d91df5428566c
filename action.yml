name: lfc check
description: >-
  Check Lingua Franka (.lf) files, bundles and workspaces with lfc; every problem becomes an
  annotation on the pull request.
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
  version:
    description: >-
      The lfc to install: a tag or commit of this repository. Empty means the source this action
      was taken from (the ref in `uses: …@ref`).
    required: false
    default: ""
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
