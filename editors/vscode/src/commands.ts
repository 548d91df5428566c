// The extension's commands, written against a small Host interface so that the wiring is
// unit-tested without a VS Code instance; extension.ts implements Host with the vscode API.
import * as path from "node:path";
import { buildInvocation, bundleFolderOf, checkInvocation, pushInvocation, type Invocation, type Settings } from "./cli";

export interface Disposable {
  dispose(): unknown;
}

export interface ActiveFile {
  path: string;
  languageId: string;
}

export interface Host {
  registerCommand(id: string, handler: (...args: unknown[]) => unknown): Disposable;
  workspaceFolders(): string[];
  /** The workspace folder that holds `file`, if any. */
  workspaceFolderOf(file: string): string | undefined;
  activeFile(): ActiveFile | undefined;
  settings(workspaceFolder: string | undefined): Settings;
  env: NodeJS.ProcessEnv;
  exists(file: string): boolean;
  /** The lfc binary, or undefined after telling the user how to fix it. */
  lfcPath(): string | undefined;
  /** Runs lfc in a terminal task; resolves with the exit code (undefined if it could not start). */
  run(command: string, invocation: Invocation): Promise<number | undefined>;
  /** Folders with a manifest.json in the workspace. */
  findBundleFolders(): Promise<string[]>;
  pick(items: string[], placeHolder: string): Promise<string | undefined>;
  showInformation(message: string): void;
  showError(message: string): void;
  /** Opens the diagram panel for the active file (or one state of it, "a.b"). */
  showDiagram(state?: string): Promise<void>;
  restartServer(): Promise<void>;
}

export const COMMAND_IDS = {
  showDiagram: "lfc.showDiagram",
  checkWorkspace: "lfc.checkWorkspace",
  buildBundle: "lfc.buildBundle",
  pushBundle: "lfc.pushBundle",
  restartServer: "lfc.restartServer",
} as const;

/** A bundle folder argument (from the explorer context or a caller) wins over the active file. */
function argumentPath(args: unknown[]): string | undefined {
  const first = args[0];
  if (typeof first === "string") return first;
  if (first !== null && typeof first === "object" && "fsPath" in first && typeof first.fsPath === "string") {
    return first.fsPath;
  }
  return undefined;
}

export async function chooseBundleFolder(host: Host, args: unknown[]): Promise<string | undefined> {
  const given = argumentPath(args);
  const start = given ?? host.activeFile()?.path;
  if (start !== undefined) {
    const folder = host.workspaceFolderOf(start) ?? path.dirname(start);
    const bundle = bundleFolderOf(start, folder, (file) => host.exists(file));
    if (bundle !== undefined) return bundle;
  }
  const candidates = (await host.findBundleFolders()).sort();
  if (candidates.length === 0) {
    host.showError("No bundle folder found: a bundle is a folder with a manifest.json and sources/*.lf.");
    return undefined;
  }
  if (candidates.length === 1) return candidates[0];
  return host.pick(candidates, "Which bundle?");
}

export async function checkWorkspace(host: Host): Promise<number | undefined> {
  const folders = host.workspaceFolders();
  if (folders.length === 0) {
    host.showError("lfc: Check workspace needs an open folder.");
    return undefined;
  }
  const lfc = host.lfcPath();
  if (lfc === undefined) return undefined;
  let worst = 0;
  for (const folder of folders) {
    const code = await host.run(lfc, checkInvocation(host.settings(folder), folder, host.env));
    if (code === undefined) return undefined;
    worst = Math.max(worst, code);
  }
  if (worst === 0) host.showInformation("lfc check: no errors.");
  else if (worst === 1) host.showError("lfc check found errors: see the Problems panel.");
  else host.showError("lfc check could not run: see its terminal.");
  return worst;
}

export async function buildBundle(host: Host, args: unknown[]): Promise<number | undefined> {
  const bundle = await chooseBundleFolder(host, args);
  if (bundle === undefined) return undefined;
  const lfc = host.lfcPath();
  if (lfc === undefined) return undefined;
  const folder = host.workspaceFolderOf(bundle) ?? path.dirname(bundle);
  const code = await host.run(lfc, buildInvocation(host.settings(folder), folder, bundle, host.env));
  if (code === 0) host.showInformation(`Built ${path.basename(bundle)}.bundle.`);
  else if (code !== undefined) host.showError(`lfc bundle failed for ${path.basename(bundle)}: see its terminal.`);
  return code;
}

export async function pushBundle(host: Host, args: unknown[]): Promise<number | undefined> {
  const bundle = await chooseBundleFolder(host, args);
  if (bundle === undefined) return undefined;
  const lfc = host.lfcPath();
  if (lfc === undefined) return undefined;
  const folder = host.workspaceFolderOf(bundle) ?? path.dirname(bundle);
  const settings = host.settings(folder);
  const code = await host.run(lfc, pushInvocation(settings, folder, bundle, host.env));
  if (code === 0) host.showInformation(`Pushed ${path.basename(bundle)} to ${settings.pushTarget || "the default core"}.`);
  else if (code !== undefined) host.showError(`lfc push failed for ${path.basename(bundle)}: see its terminal.`);
  return code;
}

export function registerCommands(host: Host): Disposable[] {
  return [
    host.registerCommand(COMMAND_IDS.showDiagram, (...args) =>
      host.showDiagram(typeof args[0] === "string" && args[0] !== "" ? args[0] : undefined),
    ),
    host.registerCommand(COMMAND_IDS.checkWorkspace, () => checkWorkspace(host)),
    host.registerCommand(COMMAND_IDS.buildBundle, (...args) => buildBundle(host, args)),
    host.registerCommand(COMMAND_IDS.pushBundle, (...args) => pushBundle(host, args)),
    host.registerCommand(COMMAND_IDS.restartServer, () => host.restartServer()),
  ];
}
