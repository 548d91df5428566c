// The debugger in VS Code: the descriptor factory that starts `lfc dap`, the configuration
// provider (F5 without launch.json), the "Run | Debug state machine | Explore" code lens and the
// Run/Debug commands on a file's root state, and what a debug hover evaluates. The decisions live in launch.ts; this file only talks to `vscode`.
import * as vscode from "vscode";
import type { Settings } from "./cli";
import { evaluatableExpression } from "./evaluatable";
import { DEBUG_COMMAND_IDS, DEBUG_TYPE, adapterProcess, launchForFile, resolveLaunch, rootState, type LaunchConfiguration } from "./launch";

export interface DebuggerHost {
  /** The lfc binary (the language server's lookup), or undefined after telling the user. */
  lfcPath(): string | undefined;
  settings(workspaceFolder: string | undefined): Settings;
  firstWorkspaceFolder(): string | undefined;
  env: NodeJS.ProcessEnv;
  log(line: string): void;
}

/** Starts `lfc dap` for every `lf` session, found like `lfc lsp` and with its environment. */
export class LfcDebugAdapterFactory implements vscode.DebugAdapterDescriptorFactory {
  constructor(private readonly host: DebuggerHost) {}

  createDebugAdapterDescriptor(session: vscode.DebugSession): vscode.ProviderResult<vscode.DebugAdapterDescriptor> {
    const binary = this.host.lfcPath();
    if (binary === undefined) {
      throw new Error("lfc was not found, so `lfc dap` cannot start. Set lfc.path or put lfc on PATH.");
    }
    const folder = session.workspaceFolder?.uri.fsPath ?? this.host.firstWorkspaceFolder();
    const adapter = adapterProcess(binary, this.host.settings(folder), folder, this.host.env);
    this.host.log(`Starting ${adapter.command} ${adapter.args.join(" ")} for "${session.name}".`);
    return new vscode.DebugAdapterExecutable(adapter.command, adapter.args, adapter.options);
  }
}

function activeFile(): { path: string; languageId: string } | undefined {
  const document = vscode.window.activeTextEditor?.document;
  return document !== undefined && document.uri.scheme === "file"
    ? { path: document.uri.fsPath, languageId: document.languageId }
    : undefined;
}

/** F5 with no launch.json (or one without a target) debugs the active `.lf` file. */
export class LfcConfigurationProvider implements vscode.DebugConfigurationProvider {
  resolveDebugConfiguration(
    _folder: vscode.WorkspaceFolder | undefined,
    config: vscode.DebugConfiguration,
  ): vscode.ProviderResult<vscode.DebugConfiguration> {
    const resolved = resolveLaunch(config as Partial<LaunchConfiguration>, activeFile());
    if ("error" in resolved) {
      void vscode.window.showErrorMessage(resolved.error);
      return undefined; // aborts the launch
    }
    return resolved.config;
  }
}

/** "Run state machine | Debug state machine | Explore" above the root state of a `.lf` file. */
export class RootStateCodeLens implements vscode.CodeLensProvider {
  provideCodeLenses(document: vscode.TextDocument): vscode.CodeLens[] {
    const root = rootState(document.getText());
    if (root === undefined) return [];
    const range = new vscode.Range(root.line, root.column, root.line, root.column + root.name.length);
    return [
      new vscode.CodeLens(range, { title: "Run state machine", command: DEBUG_COMMAND_IDS.run, arguments: [document.uri] }),
      new vscode.CodeLens(range, { title: "Debug state machine", command: DEBUG_COMMAND_IDS.debug, arguments: [document.uri] }),
      new vscode.CodeLens(range, { title: "Explore", command: DEBUG_COMMAND_IDS.explore, arguments: [document.uri] }),
    ];
  }
}

/** Debug hovers evaluate the whole access path under the mouse (`child("close").result.width`). */
export class LfEvaluatableExpressions implements vscode.EvaluatableExpressionProvider {
  provideEvaluatableExpression(document: vscode.TextDocument, position: vscode.Position): vscode.EvaluatableExpression | undefined {
    const found = evaluatableExpression(document.lineAt(position.line).text, position.character);
    if (found === undefined) return undefined;
    return new vscode.EvaluatableExpression(new vscode.Range(position.line, found.start, position.line, found.end), found.expression);
  }
}

/** A `.lf` file to run, with the launch configuration the Run/Debug commands use for it. */
export interface FileLaunch {
  document: vscode.TextDocument;
  folder: vscode.WorkspaceFolder | undefined;
  config: LaunchConfiguration;
}

/**
 * The file a command is for (the lens's argument, else the active editor) and its launch.json
 * configuration (`launchForFile`), or undefined after an error naming `title`. Shared by Run,
 * Debug and Explore, so that all three pick the same world, parameter and machine.
 */
export async function launchForCommand(title: string, argument: unknown, noDebug: boolean): Promise<FileLaunch | undefined> {
  const uri = argument instanceof vscode.Uri ? argument : vscode.window.activeTextEditor?.document.uri;
  const document = uri !== undefined ? await vscode.workspace.openTextDocument(uri) : undefined;
  if (document === undefined || document.languageId !== "lf" || document.uri.scheme !== "file") {
    void vscode.window.showErrorMessage(`lfc: ${title} needs an open .lf file.`);
    return undefined;
  }
  const root = rootState(document.getText());
  if (root === undefined) {
    void vscode.window.showErrorMessage(`${document.uri.fsPath} has no root state to run (see the Problems panel).`);
    return undefined;
  }
  const folder = vscode.workspace.getWorkspaceFolder(document.uri);
  const configurations = vscode.workspace.getConfiguration("launch", folder?.uri).get<unknown[]>("configurations", []);
  const config = launchForFile(document.uri.fsPath, root.name, configurations, folder?.uri.fsPath, noDebug);
  return { document, folder, config };
}

/** Starts a session for a file (the lens's argument, else the active editor). */
async function startStateMachine(noDebug: boolean, argument: unknown): Promise<boolean> {
  const launch = await launchForCommand(`${noDebug ? "Run" : "Debug"} state machine`, argument, noDebug);
  if (launch === undefined) return false;
  return vscode.debug.startDebugging(launch.folder, launch.config as vscode.DebugConfiguration, { noDebug });
}

export function registerDebugger(host: DebuggerHost): vscode.Disposable[] {
  return [
    vscode.debug.registerDebugAdapterDescriptorFactory(DEBUG_TYPE, new LfcDebugAdapterFactory(host)),
    vscode.debug.registerDebugConfigurationProvider(DEBUG_TYPE, new LfcConfigurationProvider()),
    vscode.languages.registerCodeLensProvider({ language: "lf", scheme: "file" }, new RootStateCodeLens()),
    vscode.languages.registerEvaluatableExpressionProvider({ language: "lf" }, new LfEvaluatableExpressions()),
    vscode.commands.registerCommand(DEBUG_COMMAND_IDS.run, (uri?: unknown) => startStateMachine(true, uri)),
    vscode.commands.registerCommand(DEBUG_COMMAND_IDS.debug, (uri?: unknown) => startStateMachine(false, uri)),
  ];
}
