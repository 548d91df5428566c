// extension.ts activated against stand-ins for the `vscode` and `vscode-languageclient/node`
// modules: which server it starts and how, what it says when lfc is missing, and that the
// commands reach tasks and the diagram webview. (No VS Code instance is needed.)
import assert from "node:assert/strict";
import { chmodSync, mkdirSync, mkdtempSync, rmSync, writeFileSync } from "node:fs";
import Module from "node:module";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { after, afterEach, beforeEach, describe, it } from "node:test";

/** Temporary folders made by these tests, removed when they end. */
const temporary: string[] = [];
function temp(prefix: string): string {
  const directory = mkdtempSync(join(tmpdir(), prefix));
  temporary.push(directory);
  return directory;
}
after(() => temporary.forEach((directory) => rmSync(directory, { recursive: true, force: true })));

type Handler = (...args: unknown[]) => unknown;

interface Recorded {
  commands: Map<string, Handler>;
  executed: unknown[][];
  errors: { message: string; actions: string[] }[];
  infos: string[];
  clients: FakeClient[];
  tasks: { task: FakeTask; execution: object }[];
  taskEnd: ((event: { execution: object; exitCode: number }) => void)[];
  panels: FakePanel[];
  debugFactories: Map<string, FakeFactory>;
  testControllers: string[];
  answer: string | undefined;
}

type FakeFactory = { createDebugAdapterDescriptor: (session: object) => FakeExecutable };

class FakeExecutable {
  constructor(
    readonly command: string,
    readonly args: string[],
    readonly options: { cwd?: string; env: Record<string, string> },
  ) {}
}

let recorded: Recorded;
let settings: Record<string, unknown>;
let activeEditor: { document: { languageId: string; uri: FakeUri } } | undefined;

class FakeUri {
  constructor(readonly fsPath: string) {}
  get scheme() {
    return "file";
  }
  static file(path: string) {
    return new FakeUri(path);
  }
  static joinPath(base: FakeUri, ...parts: string[]) {
    return new FakeUri(join(base.fsPath, ...parts));
  }
  toString() {
    return `file://${this.fsPath}`;
  }
}

class FakeClient {
  started = false;
  requests: { method: string; params: unknown }[] = [];
  constructor(
    readonly id: string,
    readonly name: string,
    readonly serverOptions: { command: string; args: string[]; options: { env: NodeJS.ProcessEnv; cwd?: string } },
    readonly clientOptions: { documentSelector: { language: string; scheme: string }[] },
  ) {
    recorded.clients.push(this);
  }
  async start() {
    this.started = true;
  }
  async stop() {
    this.started = false;
  }
  async sendRequest(method: string, params: unknown) {
    this.requests.push({ method, params });
    return { mermaid: "stateDiagram-v2\n  [*] --> start" };
  }
}

class FakeTask {
  presentationOptions: unknown;
  constructor(
    readonly definition: { type: string },
    readonly scope: unknown,
    readonly name: string,
    readonly source: string,
    readonly execution: { process: string; args: string[]; options: { cwd: string; env: Record<string, string> } },
    readonly problemMatchers: string[],
  ) {}
}

class FakePanel {
  posted: unknown[] = [];
  disposeHandlers: Handler[] = [];
  receiveHandlers: Handler[] = [];
  webview = {
    onDidReceiveMessage: (handler: Handler) => (this.receiveHandlers.push(handler), disposable),
    html: "",
    cspSource: "vscode-webview://fake",
    asWebviewUri: (uri: FakeUri) => `vscode-webview://fake${uri.fsPath}`,
    postMessage: async (message: unknown) => {
      this.posted.push(message);
      return true;
    },
  };
  constructor(readonly options: { enableScripts: boolean; localResourceRoots: FakeUri[] }) {
    recorded.panels.push(this);
  }
  onDidDispose(handler: Handler) {
    this.disposeHandlers.push(handler);
  }
  reveal() {}
}

const disposable = { dispose() {} };

const watcher = { onDidCreate: () => disposable, onDidChange: () => disposable, onDidDelete: () => disposable, dispose() {} };

const fakeVscode = {
  Uri: FakeUri,
  DebugAdapterExecutable: FakeExecutable,
  TestRunProfileKind: { Run: 1 },
  debug: {
    registerDebugAdapterDescriptorFactory: (type: string, factory: FakeFactory) => (
      recorded.debugFactories.set(type, factory), disposable
    ),
    registerDebugConfigurationProvider: () => disposable,
  },
  languages: {
    registerCodeLensProvider: () => disposable,
    registerEvaluatableExpressionProvider: () => disposable,
    registerCodeActionsProvider: () => disposable,
    createDiagnosticCollection: () => ({ clear() {}, set() {}, dispose() {} }),
  },
  CodeActionKind: { QuickFix: "quickfix" },
  tests: {
    createTestController: (id: string) => {
      recorded.testControllers.push(id);
      return { items: new Map(), createRunProfile: () => disposable, dispose() {} };
    },
  },
  ViewColumn: { Beside: -2 },
  TaskScope: { Workspace: 2 },
  TaskRevealKind: { Always: 1 },
  Task: FakeTask,
  ProcessExecution: class {
    constructor(
      readonly process: string,
      readonly args: string[],
      readonly options: object,
    ) {}
  },
  commands: {
    registerCommand: (id: string, handler: Handler) => (recorded.commands.set(id, handler), disposable),
    executeCommand: async (...args: unknown[]) => void recorded.executed.push(args),
  },
  window: {
    createOutputChannel: () => ({ appendLine() {}, dispose() {} }),
    showErrorMessage: async (message: string, ...actions: string[]) => {
      recorded.errors.push({ message, actions });
      return recorded.answer;
    },
    showInformationMessage: async (message: string) => void recorded.infos.push(message),
    showQuickPick: async () => undefined,
    get activeTextEditor() {
      return activeEditor;
    },
    createWebviewPanel: (_type: string, _title: string, _column: number, options: FakePanel["options"]) => new FakePanel(options),
    onDidChangeActiveTextEditor: () => disposable,
  },
  workspace: {
    workspaceFolders: [{ uri: FakeUri.file("/ws"), name: "ws" }],
    getConfiguration: () => ({ get: (key: string, fallback: unknown) => (key in settings ? settings[key] : fallback) }),
    getWorkspaceFolder: (uri: FakeUri) => (uri.fsPath.startsWith("/ws") ? { uri: FakeUri.file("/ws") } : undefined),
    createFileSystemWatcher: () => watcher,
    onDidChangeConfiguration: () => disposable,
    onDidChangeTextDocument: () => disposable,
    findFiles: async () => [],
  },
  tasks: {
    executeTask: async (task: FakeTask) => {
      const execution = { task };
      recorded.tasks.push({ task, execution });
      return execution;
    },
    onDidEndTaskProcess: (handler: (event: { execution: object; exitCode: number }) => void) => {
      recorded.taskEnd.push(handler);
      return disposable;
    },
  },
};

const moduleWithLoad = Module as unknown as { _load: (request: string, ...rest: unknown[]) => unknown };
const originalLoad = moduleWithLoad._load;
moduleWithLoad._load = function (request: string, ...rest: unknown[]) {
  if (request === "vscode") return fakeVscode;
  if (request === "vscode-languageclient/node") return { LanguageClient: FakeClient };
  return originalLoad.call(this, request, ...rest);
};
// eslint-disable-next-line @typescript-eslint/no-require-imports
const extension = require("../src/extension") as typeof import("../src/extension");

function context(extensionPath: string) {
  return { extensionPath, extensionUri: FakeUri.file(extensionPath), subscriptions: [] as unknown[] };
}

function fakeLfc(): { directory: string; binary: string } {
  const directory = temp("lfc-activation-");
  const binary = join(directory, "lfc");
  writeFileSync(binary, "#!/bin/sh\nexit 0\n");
  chmodSync(binary, 0o755);
  return { directory, binary };
}

const savedPath = process.env.PATH;

describe("extension activation", { skip: process.platform === "win32" }, () => {
  beforeEach(() => {
    recorded = { commands: new Map(), executed: [], errors: [], infos: [], clients: [], tasks: [], taskEnd: [], panels: [], debugFactories: new Map(), testControllers: [], answer: undefined };
    settings = {};
    activeEditor = undefined;
  });
  afterEach(async () => {
    await extension.deactivate();
    process.env.PATH = savedPath;
  });

  it("starts `lfc lsp` from PATH for lf documents, with the library path in LFC_LIB_PATH", async () => {
    const { directory, binary } = fakeLfc();
    process.env.PATH = directory;
    settings = { libraryPath: ["libs"] };
    await extension.activate(context(temp("lfc-ext-")) as never);
    assert.equal(recorded.clients.length, 1);
    const client = recorded.clients[0];
    assert.ok(client.started);
    assert.equal(client.serverOptions.command, binary);
    assert.deepEqual(client.serverOptions.args, ["lsp"]);
    assert.equal(client.serverOptions.options.env.LFC_LIB_PATH, "/ws/libs");
    assert.ok(client.clientOptions.documentSelector.some((selector) => selector.language === "lf" && selector.scheme === "file"));
    assert.deepEqual(
      [...recorded.commands.keys()].sort(),
      [
        "lfc.buildBundle",
        "lfc.checkWorkspace",
        "lfc.debugCounterexample",
        "lfc.debugStateMachine",
        "lfc.exploreStateMachine",
        "lfc.pushBundle",
        "lfc.restartServer",
        "lfc.runStateMachine",
        "lfc.showDiagram",
      ],
    );
    assert.deepEqual(recorded.testControllers, ["lfc"]);
    assert.deepEqual(recorded.errors, []);
  });

  it("starts `lfc dap` with the binary and environment of the language server", async () => {
    const { binary } = fakeLfc();
    process.env.PATH = "";
    settings = { path: binary, libraryPath: ["libs"] };
    await extension.activate(context("/nowhere") as never);
    const factory = recorded.debugFactories.get("lf");
    assert.ok(factory !== undefined, "a descriptor factory for type lf");
    const adapter = factory.createDebugAdapterDescriptor({ name: "Debug app", workspaceFolder: { uri: FakeUri.file("/ws") } });
    assert.equal(adapter.command, recorded.clients[0].serverOptions.command);
    assert.equal(adapter.command, binary);
    assert.deepEqual(adapter.args, ["dap"]);
    assert.equal(adapter.options.cwd, "/ws");
    assert.equal(adapter.options.env.LFC_LIB_PATH, recorded.clients[0].serverOptions.options.env.LFC_LIB_PATH);

    // A wrong lfc.path fails the session with the language server's advice, not a silent exit.
    settings = { path: "/nonexistent/lfc" };
    assert.throws(() => factory.createDebugAdapterDescriptor({ name: "Debug app" }), /lfc was not found/);
    await new Promise((resolve) => setImmediate(resolve));
    assert.ok(recorded.errors.some((error) => /lfc\.path points to "\/nonexistent\/lfc"/.test(error.message)), JSON.stringify(recorded.errors));
  });

  it("prefers lfc.path, then the bundled copy", async () => {
    const { binary } = fakeLfc();
    process.env.PATH = "";
    settings = { path: binary };
    await extension.activate(context("/nowhere") as never);
    assert.equal(recorded.clients[0].serverOptions.command, binary);
    await extension.deactivate();

    const extensionPath = temp("lfc-ext-");
    mkdirSync(join(extensionPath, "bin"));
    writeFileSync(join(extensionPath, "bin", "lfc"), "#!/bin/sh\n");
    chmodSync(join(extensionPath, "bin", "lfc"), 0o755);
    settings = {};
    await extension.activate(context(extensionPath) as never);
    assert.equal(recorded.clients[1].serverOptions.command, join(extensionPath, "bin", "lfc"));
  });

  it("says how to fix a missing lfc and opens the setting", async () => {
    process.env.PATH = "";
    recorded.answer = "Set lfc.path";
    await extension.activate(context(temp("lfc-ext-")) as never);
    await new Promise((resolve) => setImmediate(resolve));
    assert.equal(recorded.clients.length, 0, "no client without a binary");
    assert.equal(recorded.errors.length, 1);
    assert.match(recorded.errors[0].message, /lfc was not found/);
    assert.match(recorded.errors[0].message, /set lfc\.path/);
    assert.deepEqual(recorded.errors[0].actions, ["Set lfc.path", "Open Install Guide", "Retry"]);
    assert.deepEqual(recorded.executed, [["workbench.action.openSettings", "lfc.path"]]);
  });

  it("runs Check workspace as a task with the $lfc problem matcher", async () => {
    const { directory, binary } = fakeLfc();
    process.env.PATH = directory;
    await extension.activate(context("/nowhere") as never);
    const running = recorded.commands.get("lfc.checkWorkspace")?.() as Promise<number | undefined>;
    await new Promise((resolve) => setImmediate(resolve));
    assert.equal(recorded.tasks.length, 1);
    const { task, execution } = recorded.tasks[0];
    assert.equal(task.execution.process, binary);
    assert.deepEqual(task.execution.args, ["check", "/ws", "--format", "short", "--color", "never"]);
    assert.deepEqual(task.problemMatchers, ["$lfc"]);
    assert.equal(task.definition.type, "lfc");
    recorded.taskEnd.forEach((handler) => handler({ execution, exitCode: 0 }));
    assert.equal(await running, 0);
    assert.deepEqual(recorded.infos, ["lfc check: no errors."]);
  });

  it("opens the diagram webview and fills it from lfc/stateMachineDiagram", async () => {
    const { directory } = fakeLfc();
    process.env.PATH = directory;
    await extension.activate(context("/ext") as never);
    activeEditor = { document: { languageId: "lf", uri: FakeUri.file("/ws/app.lf") } };
    await recorded.commands.get("lfc.showDiagram")?.();
    assert.equal(recorded.panels.length, 1);
    const panel = recorded.panels[0];
    assert.ok(panel.options.enableScripts);
    assert.deepEqual(panel.options.localResourceRoots.map((uri) => uri.fsPath), ["/ext/media"]);
    assert.match(panel.webview.html, /src="vscode-webview:\/\/fake\/ext\/media\/mermaid\.min\.js"/);
    assert.deepEqual(recorded.clients[0].requests, [
      { method: "lfc/stateMachineDiagram", params: { textDocument: { uri: "file:///ws/app.lf" } } },
    ]);
    // The answer came before the webview's script listened: it waits for "ready".
    assert.deepEqual(panel.posted, []);
    panel.receiveHandlers.forEach((handler) => handler({ type: "ready" }));
    assert.deepEqual(panel.posted, [{ type: "diagram", title: "app.lf", mermaid: "stateDiagram-v2\n  [*] --> start" }]);
    assert.match(panel.webview.html, /href="vscode-webview:\/\/fake\/ext\/media\/diagram\.css"/);
  });
});
