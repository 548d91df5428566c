// Entry point: starts `lfc lsp` through vscode-languageclient and wires the commands.
import { fileURLToPath } from "node:url";
import * as fs from "node:fs";
import * as path from "node:path";
import * as vscode from "vscode";
import { LanguageClient, type LanguageClientOptions, type ServerOptions } from "vscode-languageclient/node";
import { serverEnvironment, type Invocation, type Settings } from "./cli";
import { registerCommands, type Host } from "./commands";
import { registerDebugger } from "./debugger";
import { DIAGRAM_REQUEST, DiagramController, WebviewChannel, diagramHtml, makeNonce, type DiagramParams, type DiagramResult } from "./diagram";
import { registerExplore } from "./explore";
import { notFoundAdvice, resolveLfc, type Resolution } from "./resolve";
import { TestExplorer } from "./testExplorer";
import { CoverageStore } from "./coverage";

let client: LanguageClient | undefined;
let output: vscode.OutputChannel;
let extensionContext: vscode.ExtensionContext;
let diagramPanel: vscode.WebviewPanel | undefined;
let diagramController: DiagramController | undefined;
/** The Test Explorer's last coverage run, which the diagram view draws. */
const coverage = new CoverageStore();

function firstWorkspaceFolder(): string | undefined {
  return vscode.workspace.workspaceFolders?.[0]?.uri.fsPath;
}

function readSettings(folder: string | undefined): Settings {
  const scope = folder !== undefined ? vscode.Uri.file(folder) : undefined;
  const config = vscode.workspace.getConfiguration("lfc", scope);
  return {
    libraryPath: config.get<string[]>("libraryPath", []).filter((entry) => typeof entry === "string"),
    pushTarget: config.get<string>("push.target", ""),
    pushToken: config.get<string>("push.token", ""),
  };
}

function resolveBinary(): Resolution {
  return resolveLfc({
    configuredPath: vscode.workspace.getConfiguration("lfc").get<string>("path", ""),
    env: process.env,
    platform: process.platform,
    extensionPath: extensionContext.extensionPath,
    workspaceFolder: firstWorkspaceFolder(),
  });
}

/** The binary, or undefined after a notification that says what to do. */
function lfcPath(): string | undefined {
  const resolution = resolveBinary();
  if (resolution.found) return resolution.path;
  void reportMissingBinary(resolution);
  return undefined;
}

async function reportMissingBinary(resolution: Extract<Resolution, { found: false }>): Promise<void> {
  output.appendLine(`${resolution.message}\nSearched:\n  ${resolution.searched.join("\n  ")}`);
  const advice = notFoundAdvice(resolution);
  const choice = await vscode.window.showErrorMessage(advice.message, ...advice.actions);
  if (choice === "Set lfc.path" || choice === "Open Settings") {
    await vscode.commands.executeCommand("workbench.action.openSettings", "lfc.path");
  } else if (choice === "Open Install Guide") {
    const readme = vscode.Uri.file(path.join(extensionContext.extensionPath, "README.md"));
    await vscode.commands.executeCommand("markdown.showPreview", readme);
  } else if (choice === "Retry") {
    await restartClient();
  }
}

async function startClient(): Promise<void> {
  const resolution = resolveBinary();
  if (!resolution.found) {
    void reportMissingBinary(resolution);
    return;
  }
  output.appendLine(`Starting ${resolution.path} lsp (found via ${resolution.source}).`);
  const folder = firstWorkspaceFolder();
  const settings = readSettings(folder);
  // The library path reaches the server as LFC_LIB_PATH, which lfc lsp reads like lfc check.
  const serverOptions: ServerOptions = {
    command: resolution.path,
    args: ["lsp"],
    options: { env: serverEnvironment(settings, folder, process.env), cwd: folder },
  };
  const clientOptions: LanguageClientOptions = {
    documentSelector: [
      { scheme: "file", language: "lf" },
      { scheme: "untitled", language: "lf" },
    ],
    synchronize: {
      fileEvents: vscode.workspace.createFileSystemWatcher("**/{*.lf,*.json,*.bundle,lfc.toml,tests/**/*.toml,*.op,*.ev}"),
    },
    outputChannel: output,
  };
  client = new LanguageClient("lfc", "Lingua Franka (lfc lsp)", serverOptions, clientOptions);
  try {
    await client.start();
  } catch (error) {
    const message = error instanceof Error ? error.message : String(error);
    void vscode.window.showErrorMessage(`lfc lsp did not start (${resolution.path}): ${message}`, "Open Settings").then(
      (choice) => choice && vscode.commands.executeCommand("workbench.action.openSettings", "lfc.path"),
    );
    client = undefined;
  }
}

async function stopClient(): Promise<void> {
  const running = client;
  client = undefined;
  if (running !== undefined) {
    try {
      await running.stop();
    } catch (error) {
      output.appendLine(`stopping lfc lsp: ${String(error)}`);
    }
  }
}

async function restartClient(): Promise<void> {
  await stopClient();
  await startClient();
}

function runTask(command: string, invocation: Invocation): Promise<number | undefined> {
  const folder = vscode.workspace.getWorkspaceFolder(vscode.Uri.file(invocation.cwd));
  const task = new vscode.Task(
    { type: "lfc", command: invocation.args[0] ?? "" },
    folder ?? vscode.TaskScope.Workspace,
    invocation.title,
    "lfc",
    new vscode.ProcessExecution(command, invocation.args, { cwd: invocation.cwd, env: invocation.env }),
    ["$lfc"],
  );
  task.presentationOptions = { reveal: vscode.TaskRevealKind.Always, clear: true };
  return new Promise((resolve) => {
    let execution: vscode.TaskExecution | undefined;
    const ended = vscode.tasks.onDidEndTaskProcess((event) => {
      if (execution !== undefined && event.execution === execution) {
        ended.dispose();
        resolve(event.exitCode);
      }
    });
    vscode.tasks.executeTask(task).then(
      (started) => (execution = started),
      (error) => {
        ended.dispose();
        void vscode.window.showErrorMessage(`Could not run ${invocation.title}: ${String(error)}`);
        resolve(undefined);
      },
    );
  });
}

async function showDiagram(state?: string): Promise<void> {
  const editor = vscode.window.activeTextEditor;
  const document = editor?.document.languageId === "lf" ? editor.document : undefined;
  if (document === undefined && diagramController?.trackedUri === undefined) {
    void vscode.window.showErrorMessage("lfc: Show state machine diagram needs an open .lf file.");
    return;
  }
  if (client === undefined) {
    void vscode.window.showErrorMessage("lfc lsp is not running, so there is no diagram. See the lfc output.");
    return;
  }
  const media = vscode.Uri.joinPath(extensionContext.extensionUri, "media");
  if (diagramPanel === undefined) {
    const panel = vscode.window.createWebviewPanel("lfcDiagram", "State machine diagram", vscode.ViewColumn.Beside, {
      enableScripts: true,
      localResourceRoots: [media],
      retainContextWhenHidden: true,
    });
    const webview = panel.webview;
    webview.html = diagramHtml({
      cspSource: webview.cspSource,
      nonce: makeNonce(),
      mermaidUri: webview.asWebviewUri(vscode.Uri.joinPath(media, "mermaid.min.js")).toString(),
      scriptUri: webview.asWebviewUri(vscode.Uri.joinPath(media, "diagram.js")).toString(),
      styleUri: webview.asWebviewUri(vscode.Uri.joinPath(media, "diagram.css")).toString(),
    });
    const channel = new WebviewChannel((message) => void webview.postMessage(message));
    const controller = new DiagramController(
      {
        request: (params: DiagramParams) => {
          if (client === undefined) return Promise.reject(new Error("lfc lsp is not running."));
          return client.sendRequest<DiagramResult>(DIAGRAM_REQUEST, params);
        },
      },
      (message) => channel.post(message),
      250,
      (uri) => (uri.startsWith("file:") ? coverage.overlayFor(fileURLToPath(uri)) : undefined),
    );
    const subscriptions = [
      coverage.onChange(() => void controller.coverageChanged()),
      webview.onDidReceiveMessage((message: unknown) => channel.received(message)),
      vscode.workspace.onDidChangeTextDocument((event) => controller.changed(event.document.uri.toString())),
      vscode.window.onDidChangeActiveTextEditor((active) => {
        if (active?.document.languageId === "lf") void controller.show(active.document.uri.toString());
      }),
    ];
    panel.onDidDispose(() => {
      controller.dispose();
      subscriptions.forEach((subscription) => subscription.dispose());
      diagramPanel = undefined;
      diagramController = undefined;
    });
    diagramPanel = panel;
    diagramController = controller;
  } else {
    diagramPanel.reveal(vscode.ViewColumn.Beside, true);
  }
  if (document !== undefined) await diagramController?.show(document.uri.toString(), state);
}

export async function activate(context: vscode.ExtensionContext): Promise<void> {
  extensionContext = context;
  output = vscode.window.createOutputChannel("lfc");
  context.subscriptions.push(output);

  const host: Host = {
    registerCommand: (id, handler) => vscode.commands.registerCommand(id, handler),
    workspaceFolders: () => (vscode.workspace.workspaceFolders ?? []).map((folder) => folder.uri.fsPath),
    workspaceFolderOf: (file) => vscode.workspace.getWorkspaceFolder(vscode.Uri.file(file))?.uri.fsPath,
    activeFile: () => {
      const document = vscode.window.activeTextEditor?.document;
      return document !== undefined && document.uri.scheme === "file"
        ? { path: document.uri.fsPath, languageId: document.languageId }
        : undefined;
    },
    settings: readSettings,
    env: process.env,
    exists: (file) => fs.existsSync(file),
    lfcPath,
    run: runTask,
    findBundleFolders: async () => {
      const manifests = await vscode.workspace.findFiles("**/manifest.json", "**/{node_modules,target,.git}/**");
      return manifests
        .map((uri) => path.dirname(uri.fsPath))
        .filter((directory) => fs.existsSync(path.join(directory, "sources")));
    },
    pick: (items, placeHolder) => Promise.resolve(vscode.window.showQuickPick(items, { placeHolder })),
    showInformation: (message) => void vscode.window.showInformationMessage(message),
    showError: (message) => void vscode.window.showErrorMessage(message),
    showDiagram,
    restartServer: restartClient,
  };
  context.subscriptions.push(...registerCommands(host));
  // The debugger and the Test Explorer find lfc exactly as the language server does (lfcPath).
  context.subscriptions.push(
    ...registerDebugger({
      lfcPath,
      settings: readSettings,
      firstWorkspaceFolder,
      env: process.env,
      log: (line) => output.appendLine(line),
    }),
    new TestExplorer({ lfcPath, settings: readSettings, env: process.env, coverage }),
    // Counterexamples go to the extension's storage for this workspace, not into the sources.
    ...registerExplore({
      lfcPath,
      settings: readSettings,
      env: process.env,
      storageDirectory: () => (context.storageUri ?? context.globalStorageUri).fsPath,
      log: (line) => output.appendLine(line),
      showOutput: () => output.show(true),
    }).disposables,
  );
  context.subscriptions.push(
    vscode.workspace.onDidChangeConfiguration((event) => {
      if (event.affectsConfiguration("lfc.path") || event.affectsConfiguration("lfc.libraryPath")) {
        void restartClient();
      }
    }),
  );
  await startClient();
}

export function deactivate(): Promise<void> {
  return stopClient();
}
