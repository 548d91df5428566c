// The debugger's pieces that need no VS Code: the `lfc dap` process, the launch configuration
// filled in when there is no launch.json, and the root state that the code lens sits on.
// extension.ts wires them to the `vscode` API; they are unit-tested on their own.
import * as path from "node:path";
import { serverEnvironment, type Settings } from "./cli";
import type { ActiveFile } from "./commands";

/** The debug type of `contributes.debuggers` and of every `lf` launch configuration. */
export const DEBUG_TYPE = "lf";

/** The commands behind the code lens and the editor's run menu (explore: src/explore.ts). */
export const DEBUG_COMMAND_IDS = {
  run: "lfc.runStateMachine",
  debug: "lfc.debugStateMachine",
  explore: "lfc.exploreStateMachine",
} as const;

/** A launch configuration of type `lf` (the attributes of `contributes.debuggers`). */
export interface LaunchConfiguration {
  type: string;
  request: string;
  name: string;
  /** A `.lf` file, a compiled `.json` or a `.bundle`. */
  program?: string;
  /** A state machine by name, looked up in the workspace (the attribute of Franka's extension). */
  stateMachine?: string;
  /** The root's parameter: an object, or the path of a JSON file. */
  parameter?: unknown;
  /** The world file (TOML): services, operations, stubs. */
  world?: string;
  /** Library folders searched for linked machines, in addition to `lfc.libraryPath`. */
  libPath?: string | string[];
  stopOnEntry?: boolean;
  /** Virtual seconds after which a run without a root port stops. */
  maxTime?: number;
  /** An `lfc test` file: debug its test as `lfc test` runs it (machine, parameter, world). */
  test?: string;
  /** The `[[test]]` of `test` to debug (needed when the file holds several). */
  testName?: string;
  /** Set by VS Code for "Run Without Debugging". */
  noDebug?: boolean;
  [key: string]: unknown;
}

/** How the extension starts the adapter: `lfc dap`, in the workspace folder, with LFC_LIB_PATH. */
export interface AdapterProcess {
  command: string;
  args: string[];
  /** The whole environment (VS Code replaces the adapter's environment with it). */
  options: { cwd?: string; env: Record<string, string> };
}

/**
 * `lfc dap` with the environment of `lfc lsp` (the library path travels in LFC_LIB_PATH), so
 * the debugger links the same machines the language server checks.
 */
export function adapterProcess(
  binary: string,
  settings: Settings,
  workspaceFolder: string | undefined,
  inherited: NodeJS.ProcessEnv,
): AdapterProcess {
  const env: Record<string, string> = {};
  for (const [key, value] of Object.entries(serverEnvironment(settings, workspaceFolder, inherited))) {
    if (value !== undefined) env[key] = value;
  }
  return { command: binary, args: ["dap"], options: { cwd: workspaceFolder, env } };
}

/** The configuration for one file: what F5 without launch.json and the code lens start. */
export function fileLaunch(file: string, rootName?: string, noDebug = false): LaunchConfiguration {
  const name = `${noDebug ? "Run" : "Debug"} ${rootName ?? path.basename(file, path.extname(file))}`;
  const config: LaunchConfiguration = { type: DEBUG_TYPE, request: "launch", name, program: file };
  if (noDebug) config.noDebug = true;
  return config;
}

export type Resolved = { config: LaunchConfiguration } | { error: string };

/**
 * Completes a configuration before the session starts. An empty one (F5 with no launch.json)
 * debugs the active `.lf` file; one without `program`, `stateMachine` or `test` takes the active file
 * too. Anything else is passed on unchanged: `lfc dap` checks the attributes and answers a bad
 * launch with its diagnostics.
 */
export function resolveLaunch(config: Partial<LaunchConfiguration>, active: ActiveFile | undefined): Resolved {
  const empty = config.type === undefined && config.request === undefined && config.name === undefined;
  const hasTarget = typeof config.program === "string" || typeof config.stateMachine === "string" || typeof config.test === "string";
  if (!empty && hasTarget) return { config: config as LaunchConfiguration };
  if (active === undefined || active.languageId !== "lf") {
    return {
      error:
        "Nothing to debug: open a .lf file, or give the launch configuration a `program` (a .lf file, compiled .json or .bundle) or a `stateMachine` name.",
    };
  }
  if (empty) return { config: fileLaunch(active.path) };
  return {
    config: { ...config, type: config.type ?? DEBUG_TYPE, request: config.request ?? "launch", name: config.name ?? "Debug", program: active.path },
  };
}

/** `${file}`, `${fileDirname}` and `${workspaceFolder}` in a launch attribute, as VS Code expands them. */
export function expandVariables(value: string, file: string, workspaceFolder: string | undefined): string {
  let result = value.split("${file}").join(file).split("${fileDirname}").join(path.dirname(file));
  if (workspaceFolder !== undefined) result = result.split("${workspaceFolder}").join(workspaceFolder);
  return result;
}

/**
 * The launch.json configuration to use for a file's code lens: the first `lf` launch whose
 * `program` is this file (so its world and parameter apply), else a plain one for the file.
 * `${workspaceFolder}` and `${file}` are expanded the way VS Code does before comparing.
 */
export function launchForFile(
  file: string,
  rootName: string,
  configurations: readonly unknown[],
  workspaceFolder: string | undefined,
  noDebug: boolean,
): LaunchConfiguration {
  const expand = (value: string) => {
    const result = expandVariables(value, file, workspaceFolder);
    return workspaceFolder !== undefined && !path.isAbsolute(result) ? path.join(workspaceFolder, result) : result;
  };
  for (const candidate of configurations) {
    if (typeof candidate !== "object" || candidate === null) continue;
    const config = candidate as Partial<LaunchConfiguration>;
    if (config.type !== DEBUG_TYPE || config.request !== "launch" || typeof config.program !== "string") continue;
    if (path.resolve(expand(config.program)) !== path.resolve(file)) continue;
    const chosen = { ...config, program: file } as LaunchConfiguration;
    if (noDebug) chosen.noDebug = true;
    return chosen;
  }
  return fileLaunch(file, rootName, noDebug);
}

export interface RootState {
  name: string;
  /** 0-based line and column of the root's name. */
  line: number;
  column: number;
}

/**
 * The root state of a `.lf` text: the first code line, `name {` or `name <- library` (spec §2:
 * a file holds one root). Comments (`--`) and blank lines before it are skipped; a file whose
 * first code is something else has no root here (the language server reports why).
 */
export function rootState(text: string): RootState | undefined {
  const lines = text.split(/\r?\n/);
  for (let line = 0; line < lines.length; line++) {
    const code = lines[line].replace(/--.*$/, "");
    if (code.trim() === "") continue;
    const match = /^(\s*)([A-Za-z_][A-Za-z0-9_]*)\s*(\{|<-|$)/.exec(code);
    if (match === null) return undefined;
    if (match[3] === "") {
      // `name` alone: the root when the next code line opens its body.
      const next = lines.slice(line + 1).find((rest) => rest.replace(/--.*$/, "").trim() !== "");
      if (next === undefined || !/^\s*(\{|<-)/.test(next)) return undefined;
    }
    return { name: match[2], line, column: match[1].length };
  }
  return undefined;
}
