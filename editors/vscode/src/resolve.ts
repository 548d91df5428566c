// Finding the `lfc` binary: the `lfc.path` setting, then PATH, then the copy bundled in the
// extension (bin/lfc). Pure apart from the injected file-system check, so it is unit-tested.
import * as fs from "node:fs";
import * as path from "node:path";

export type BinarySource = "setting" | "PATH" | "bundled";

export interface ResolveInput {
  /** The `lfc.path` setting ("" when unset); `~` and `${workspaceFolder}` are expanded. */
  configuredPath: string;
  /** The process environment (PATH, PATHEXT, HOME). */
  env: NodeJS.ProcessEnv;
  platform: NodeJS.Platform;
  /** The extension's install folder (context.extensionPath). */
  extensionPath: string;
  /** The first workspace folder, for `${workspaceFolder}` and relative settings. */
  workspaceFolder?: string;
  /** Is `file` an executable regular file? Defaults to a real check on disk. */
  isExecutable?: (file: string) => boolean;
}

export type Resolution =
  | { found: true; path: string; source: BinarySource }
  | { found: false; message: string; configuredPath?: string; searched: string[] };

export function isExecutableFile(file: string): boolean {
  try {
    const stat = fs.statSync(file);
    if (!stat.isFile()) return false;
    if (process.platform === "win32") return true;
    fs.accessSync(file, fs.constants.X_OK);
    return true;
  } catch {
    return false;
  }
}

function pathModule(platform: NodeJS.Platform): path.PlatformPath {
  return platform === "win32" ? path.win32 : path.posix;
}

function executableNames(platform: NodeJS.Platform, env: NodeJS.ProcessEnv): string[] {
  if (platform !== "win32") return ["lfc"];
  const extensions = (env.PATHEXT ?? ".COM;.EXE;.BAT;.CMD").split(";").filter((ext) => ext !== "");
  return extensions.map((ext) => `lfc${ext.toLowerCase()}`);
}

/** Expands `~` and `${workspaceFolder}` and makes a relative setting absolute (workspace first). */
export function expandConfiguredPath(
  value: string,
  env: NodeJS.ProcessEnv,
  platform: NodeJS.Platform,
  workspaceFolder?: string,
): string {
  const p = pathModule(platform);
  let result = value.trim();
  const home = env.HOME ?? env.USERPROFILE;
  if (home && (result === "~" || result.startsWith("~/") || result.startsWith("~\\"))) {
    result = p.join(home, result.slice(1));
  }
  if (workspaceFolder) result = result.split("${workspaceFolder}").join(workspaceFolder);
  if (!p.isAbsolute(result) && workspaceFolder && (result.includes("/") || result.includes("\\"))) {
    result = p.join(workspaceFolder, result);
  }
  return result;
}

export function resolveLfc(input: ResolveInput): Resolution {
  const { env, platform } = input;
  const p = pathModule(platform);
  const isExecutable = input.isExecutable ?? isExecutableFile;
  const searched: string[] = [];
  const names = executableNames(platform, env);

  if (input.configuredPath.trim() !== "") {
    const configured = expandConfiguredPath(input.configuredPath, env, platform, input.workspaceFolder);
    // A bare name in the setting ("lfc-nightly") is looked up on PATH like a shell would.
    const candidates = p.isAbsolute(configured)
      ? [configured, ...(platform === "win32" && !/\.\w+$/.test(configured) ? [configured + ".exe"] : [])]
      : pathDirectories(env, platform).map((directory) => p.join(directory, configured));
    for (const candidate of candidates) {
      searched.push(candidate);
      if (isExecutable(candidate)) return { found: true, path: candidate, source: "setting" };
    }
    return {
      found: false,
      configuredPath: configured,
      searched,
      message: `The setting lfc.path points to "${configured}", which is not an executable file.`,
    };
  }

  for (const directory of pathDirectories(env, platform)) {
    for (const name of names) {
      const candidate = p.join(directory, name);
      searched.push(candidate);
      if (isExecutable(candidate)) return { found: true, path: candidate, source: "PATH" };
    }
  }

  const bundledName = platform === "win32" ? "lfc.exe" : "lfc";
  const bundled = p.join(input.extensionPath, "bin", bundledName);
  searched.push(bundled);
  if (isExecutable(bundled)) return { found: true, path: bundled, source: "bundled" };

  return {
    found: false,
    searched,
    message: "lfc was not found: lfc.path is not set, no lfc is on PATH and this extension has no bundled copy.",
  };
}

export function pathDirectories(env: NodeJS.ProcessEnv, platform: NodeJS.Platform): string[] {
  const value = platform === "win32" ? (env.Path ?? env.PATH ?? "") : (env.PATH ?? "");
  const delimiter = platform === "win32" ? ";" : ":";
  return value.split(delimiter).filter((directory) => directory !== "");
}

/** The text and the fix offered when no binary was found. */
export function notFoundAdvice(resolution: Extract<Resolution, { found: false }>): {
  message: string;
  actions: string[];
} {
  const install = "Install lfc (from the lfc repository: cargo install --path crates/lfc) or set lfc.path to the lfc binary.";
  return {
    message: `${resolution.message} ${install}`,
    actions: resolution.configuredPath !== undefined ? ["Open Settings", "Retry"] : ["Set lfc.path", "Open Install Guide", "Retry"],
  };
}
