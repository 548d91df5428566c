// The lfc command lines behind the editor commands, and the environment lfc runs in.
// Pure functions: unit-tested without VS Code.
import * as path from "node:path";

export interface Settings {
  /** lfc.libraryPath, as written (relative entries are relative to the workspace folder). */
  libraryPath: string[];
  /** lfc.push.target: the core's URL. */
  pushTarget: string;
  /** lfc.push.token ("" when none). */
  pushToken: string;
}

export interface Invocation {
  /** Shown in the terminal tab and in messages. */
  title: string;
  args: string[];
  cwd: string;
  /** Variables added to the inherited environment. */
  env: Record<string, string>;
}

/** Library path entries made absolute against the workspace folder, empty entries dropped. */
export function libraryDirectories(settings: Settings, workspaceFolder: string): string[] {
  return settings.libraryPath
    .map((entry) => entry.trim())
    .filter((entry) => entry !== "")
    .map((entry) => (path.isAbsolute(entry) ? entry : path.join(workspaceFolder, entry)));
}

/** LFC_LIB_PATH for the library path (`:`-separated, `;` on Windows), before an inherited one. */
export function libraryEnvironment(
  settings: Settings,
  workspaceFolder: string,
  inherited: NodeJS.ProcessEnv,
): Record<string, string> {
  const directories = libraryDirectories(settings, workspaceFolder);
  if (directories.length === 0) return {};
  const own = directories.join(path.delimiter);
  return { LFC_LIB_PATH: inherited.LFC_LIB_PATH ? `${own}${path.delimiter}${inherited.LFC_LIB_PATH}` : own };
}

/** The environment of `lfc lsp`: LFC_LIB_PATH holds the library path (`:`-separated, `;` on Windows). */
export function serverEnvironment(
  settings: Settings,
  workspaceFolder: string | undefined,
  inherited: NodeJS.ProcessEnv,
): NodeJS.ProcessEnv {
  if (workspaceFolder === undefined) return { ...inherited };
  return { ...inherited, ...libraryEnvironment(settings, workspaceFolder, inherited) };
}

/**
 * `lfc check FOLDER --format short` (the short format feeds the `$lfc` problem matcher). The
 * library path travels in LFC_LIB_PATH for every command, which lfc reads like `--lib-path`.
 */
export function checkInvocation(settings: Settings, workspaceFolder: string, inherited: NodeJS.ProcessEnv): Invocation {
  return {
    title: "lfc check",
    args: ["check", workspaceFolder, "--format", "short", "--color", "never"],
    cwd: workspaceFolder,
    env: libraryEnvironment(settings, workspaceFolder, inherited),
  };
}

/** `lfc bundle BUNDLE_DIR`: writes `<bundle>.bundle` next to the folder. */
export function buildInvocation(
  settings: Settings,
  workspaceFolder: string,
  bundleDirectory: string,
  inherited: NodeJS.ProcessEnv,
): Invocation {
  return {
    title: `lfc bundle ${path.basename(bundleDirectory)}`,
    args: ["bundle", bundleDirectory],
    cwd: workspaceFolder,
    env: libraryEnvironment(settings, workspaceFolder, inherited),
  };
}

/** `lfc push BUNDLE --core URL`; the token goes through LFC_TOKEN, never the command line. */
export function pushInvocation(
  settings: Settings,
  workspaceFolder: string,
  bundle: string,
  inherited: NodeJS.ProcessEnv,
): Invocation {
  const args = ["push", bundle];
  if (settings.pushTarget.trim() !== "") args.push("--core", settings.pushTarget.trim());
  const env: Record<string, string> = libraryEnvironment(settings, workspaceFolder, inherited);
  if (settings.pushToken !== "") env.LFC_TOKEN = settings.pushToken;
  return { title: `lfc push ${path.basename(bundle)}`, args, cwd: workspaceFolder, env };
}

/**
 * The bundle folder a file belongs to: the nearest ancestor (or the folder itself) with a
 * manifest.json, not above the workspace folder. `exists` is injected for tests.
 */
export function bundleFolderOf(file: string, workspaceFolder: string, exists: (p: string) => boolean): string | undefined {
  let directory = exists(path.join(file, "manifest.json")) ? file : path.dirname(file);
  const root = path.resolve(workspaceFolder);
  for (;;) {
    if (exists(path.join(directory, "manifest.json"))) return directory;
    const relative = path.relative(root, directory);
    if (relative === "" || relative.startsWith("..") || path.isAbsolute(relative)) return undefined;
    const parent = path.dirname(directory);
    if (parent === directory) return undefined;
    directory = parent;
  }
}
