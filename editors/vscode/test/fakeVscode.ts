// A stand-in for the parts of the `vscode` module that debugger.ts, testExplorer.ts and
// explore.ts use: debug registrations, code lenses, the testing API (controller, items, runs,
// coverage), diagnostics and code actions, progress notifications and the workspace.
// It records what the extension does; `install()` makes `require("vscode")` return it.
import Module from "node:module";
import { join } from "node:path";

type Handler = (...args: unknown[]) => unknown;
export const disposable = { dispose() {} };

export class Uri {
  constructor(readonly fsPath: string) {}
  get scheme() {
    return "file";
  }
  static file(path: string) {
    return new Uri(path);
  }
  static joinPath(base: Uri, ...parts: string[]) {
    return new Uri(join(base.fsPath, ...parts));
  }
  toString() {
    return `file://${this.fsPath}`;
  }
}

export class Position {
  constructor(
    readonly line: number,
    readonly character: number,
  ) {}
}

export class Range {
  readonly start: Position;
  readonly end: Position;
  constructor(startLine: number, startCharacter: number, endLine: number, endCharacter: number) {
    this.start = new Position(startLine, startCharacter);
    this.end = new Position(endLine, endCharacter);
  }
}

export class Location {
  constructor(
    readonly uri: Uri,
    readonly range: Range | Position,
  ) {}
}

export class CodeLens {
  constructor(
    readonly range: Range,
    readonly command: { title: string; command: string; arguments?: unknown[] },
  ) {}
}

export class EvaluatableExpression {
  constructor(
    readonly range: Range,
    readonly expression?: string,
  ) {}
}

export class Diagnostic {
  source: string | undefined;
  code: string | number | undefined;
  constructor(
    readonly range: Range,
    readonly message: string,
    readonly severity: number,
  ) {}
}

export const DiagnosticSeverity = { Error: 0, Warning: 1, Information: 2, Hint: 3 };

export class CodeAction {
  diagnostics: Diagnostic[] | undefined;
  isPreferred: boolean | undefined;
  command: { title: string; command: string; arguments?: unknown[] } | undefined;
  constructor(
    readonly title: string,
    readonly kind: string,
  ) {}
}

/** A DiagnosticCollection that keeps what was set, by file. */
export class DiagnosticCollection {
  readonly entries = new Map<string, Diagnostic[]>();
  constructor(readonly name: string) {}
  set(uri: Uri, diagnostics: Diagnostic[]) {
    this.entries.set(uri.fsPath, diagnostics);
  }
  clear() {
    this.entries.clear();
  }
  dispose() {
    this.entries.clear();
  }
}

/** A progress notification: its options, its reports, and a cancel button for the test. */
export interface Progress {
  options: { title?: string; cancellable?: boolean; location?: number };
  reports: { message?: string }[];
  cancel(): void;
}

export class DebugAdapterExecutable {
  constructor(
    readonly command: string,
    readonly args: string[],
    readonly options: { cwd?: string; env?: NodeJS.ProcessEnv },
  ) {}
}

export class TestMessage {
  location: Location | undefined;
  constructor(readonly message: string) {}
}

export class TestCoverageCount {
  constructor(
    readonly covered: number,
    readonly total: number,
  ) {}
}

export class BranchCoverage {
  constructor(
    readonly executed: number,
    readonly location?: Position | Range,
    readonly label?: string,
  ) {}
}

export class StatementCoverage {
  constructor(
    readonly executed: number,
    readonly location: Position | Range,
    readonly branches: BranchCoverage[] = [],
  ) {}
}

export class DeclarationCoverage {
  constructor(
    readonly name: string,
    readonly executed: number,
    readonly location: Position | Range,
  ) {}
}

export class FileCoverage {
  constructor(
    readonly uri: Uri,
    readonly statementCoverage: TestCoverageCount,
    readonly branchCoverage?: TestCoverageCount,
    readonly declarationCoverage?: TestCoverageCount,
  ) {}
}

export class TestItemCollection {
  private readonly map = new Map<string, TestItem>();
  constructor(private readonly owner: TestItem | undefined) {}
  get size() {
    return this.map.size;
  }
  add(item: TestItem) {
    item.parent = this.owner;
    this.map.set(item.id, item);
  }
  replace(items: TestItem[]) {
    this.map.clear();
    items.forEach((item) => this.add(item));
  }
  get(id: string) {
    return this.map.get(id);
  }
  delete(id: string) {
    this.map.delete(id);
  }
  forEach(callback: (item: TestItem) => void) {
    [...this.map.values()].forEach(callback);
  }
  all() {
    return [...this.map.values()];
  }
}

export class TestItem {
  parent: TestItem | undefined;
  range: Range | undefined;
  readonly children = new TestItemCollection(this);
  constructor(
    readonly id: string,
    readonly label: string,
    readonly uri: Uri | undefined,
  ) {}
}

export interface RunEvent {
  kind: "enqueued" | "started" | "passed" | "failed" | "errored" | "skipped";
  id: string;
  messages?: TestMessage[];
}

export class TestRun {
  events: RunEvent[] = [];
  output = "";
  ended = false;
  coverage: FileCoverage[] = [];
  addCoverage(coverage: FileCoverage) {
    this.coverage.push(coverage);
  }
  enqueued(item: TestItem) {
    this.events.push({ kind: "enqueued", id: item.id });
  }
  started(item: TestItem) {
    this.events.push({ kind: "started", id: item.id });
  }
  passed(item: TestItem) {
    this.events.push({ kind: "passed", id: item.id });
  }
  skipped(item: TestItem) {
    this.events.push({ kind: "skipped", id: item.id });
  }
  failed(item: TestItem, message: TestMessage | TestMessage[]) {
    this.events.push({ kind: "failed", id: item.id, messages: ([] as TestMessage[]).concat(message) });
  }
  errored(item: TestItem, message: TestMessage | TestMessage[]) {
    this.events.push({ kind: "errored", id: item.id, messages: ([] as TestMessage[]).concat(message) });
  }
  appendOutput(text: string) {
    this.output += text;
  }
  end() {
    this.ended = true;
  }
  /** The last verdict per test id. */
  verdicts(): Map<string, RunEvent> {
    const verdicts = new Map<string, RunEvent>();
    for (const event of this.events) {
      if (event.kind !== "enqueued" && event.kind !== "started") verdicts.set(event.id, event);
    }
    return verdicts;
  }
}

export interface RunProfile {
  label: string;
  kind: number;
  handler: Handler;
  isDefault: boolean;
  /** Set by the extension on a coverage profile. */
  loadDetailedCoverage?: (run: TestRun, coverage: FileCoverage, token: unknown) => Promise<unknown[]>;
  dispose(): void;
}

export class TestController {
  readonly items = new TestItemCollection(undefined);
  resolveHandler: ((item?: TestItem) => Promise<void>) | undefined;
  refreshHandler: (() => Promise<void>) | undefined;
  profiles: RunProfile[] = [];
  runs: TestRun[] = [];
  constructor(
    readonly id: string,
    readonly label: string,
  ) {}
  createTestItem(id: string, label: string, uri?: Uri) {
    return new TestItem(id, label, uri);
  }
  createRunProfile(label: string, kind: number, handler: Handler, isDefault: boolean) {
    const profile: RunProfile = { label, kind, handler, isDefault, dispose() {} };
    this.profiles.push(profile);
    return profile;
  }
  createTestRun() {
    const run = new TestRun();
    this.runs.push(run);
    return run;
  }
  dispose() {}
}

export interface Recorded {
  commands: Map<string, Handler>;
  factories: Map<string, { createDebugAdapterDescriptor: Handler }>;
  providers: Map<string, { resolveDebugConfiguration: Handler }>;
  codeLensProviders: { selector: unknown; provider: { provideCodeLenses: Handler } }[];
  codeActionProviders: { selector: unknown; provider: { provideCodeActions: Handler }; metadata: unknown }[];
  diagnosticCollections: DiagnosticCollection[];
  progress: Progress[];
  infos: string[];
  warnings: string[];
  /** Every notification's buttons. */
  buttons: { message: string; buttons: string[] }[];
  /** What commands.executeCommand was asked. */
  executed: unknown[][];
  expressionProviders: { selector: unknown; provider: { provideEvaluatableExpression: Handler } }[];
  started: { folder: unknown; config: Record<string, unknown>; options: unknown }[];
  errors: string[];
  controllers: TestController[];
  watchers: { glob: string; handlers: Map<string, Handler> }[];
}

export const state = {
  recorded: undefined as unknown as Recorded,
  workspaceFolders: [] as { uri: Uri; name: string }[],
  /** launch.json's `configurations`. */
  launchConfigurations: [] as unknown[],
  activeEditor: undefined as { document: FakeDocument } | undefined,
  documents: new Map<string, FakeDocument>(),
  /** What workspace.findFiles answers. */
  files: [] as string[],
  /** The button a notification answers with. */
  answer: undefined as string | undefined,
};

export interface FakeDocument {
  uri: Uri;
  languageId: string;
  getText(): string;
  lineAt(line: number): { text: string };
}

export function reset(): Recorded {
  state.recorded = {
    commands: new Map(),
    factories: new Map(),
    providers: new Map(),
    codeLensProviders: [],
    codeActionProviders: [],
    diagnosticCollections: [],
    progress: [],
    infos: [],
    warnings: [],
    buttons: [],
    executed: [],
    expressionProviders: [],
    started: [],
    errors: [],
    controllers: [],
    watchers: [],
  };
  state.workspaceFolders = [];
  state.launchConfigurations = [];
  state.activeEditor = undefined;
  state.documents = new Map();
  state.files = [];
  state.answer = undefined;
  return state.recorded;
}
reset();

/** Records a notification and its buttons; answers with `state.answer` (the button "clicked"). */
function notify(list: string[], message: string, buttons: string[]): string | undefined {
  list.push(message);
  state.recorded.buttons.push({ message, buttons });
  return state.answer;
}

export const fakeVscode = {
  Uri,
  Range,
  Position,
  Location,
  CodeLens,
  DebugAdapterExecutable,
  EvaluatableExpression,
  TestMessage,
  Diagnostic,
  DiagnosticSeverity,
  CodeAction,
  CodeActionKind: { QuickFix: "quickfix" },
  ProgressLocation: { SourceControl: 1, Window: 10, Notification: 15 },
  TestCoverageCount,
  FileCoverage,
  StatementCoverage,
  BranchCoverage,
  DeclarationCoverage,
  TestRunProfileKind: { Run: 1, Debug: 2, Coverage: 3 },
  commands: {
    registerCommand: (id: string, handler: Handler) => (state.recorded.commands.set(id, handler), disposable),
    executeCommand: async (...args: unknown[]) => void state.recorded.executed.push(args),
  },
  debug: {
    registerDebugAdapterDescriptorFactory: (type: string, factory: { createDebugAdapterDescriptor: Handler }) => (
      state.recorded.factories.set(type, factory), disposable
    ),
    registerDebugConfigurationProvider: (type: string, provider: { resolveDebugConfiguration: Handler }) => (
      state.recorded.providers.set(type, provider), disposable
    ),
    startDebugging: async (folder: unknown, config: Record<string, unknown>, options: unknown) => {
      state.recorded.started.push({ folder, config, options });
      return true;
    },
  },
  languages: {
    registerCodeLensProvider: (selector: unknown, provider: { provideCodeLenses: Handler }) => (
      state.recorded.codeLensProviders.push({ selector, provider }), disposable
    ),
    registerEvaluatableExpressionProvider: (selector: unknown, provider: { provideEvaluatableExpression: Handler }) => (
      state.recorded.expressionProviders.push({ selector, provider }), disposable
    ),
    registerCodeActionsProvider: (selector: unknown, provider: { provideCodeActions: Handler }, metadata: unknown) => (
      state.recorded.codeActionProviders.push({ selector, provider, metadata }), disposable
    ),
    createDiagnosticCollection: (name: string) => {
      const collection = new DiagnosticCollection(name);
      state.recorded.diagnosticCollections.push(collection);
      return collection;
    },
  },
  tests: {
    createTestController: (id: string, label: string) => {
      const controller = new TestController(id, label);
      state.recorded.controllers.push(controller);
      return controller;
    },
  },
  window: {
    get activeTextEditor() {
      return state.activeEditor;
    },
    showErrorMessage: async (message: string, ...buttons: string[]) => notify(state.recorded.errors, message, buttons),
    showWarningMessage: async (message: string, ...buttons: string[]) => notify(state.recorded.warnings, message, buttons),
    showInformationMessage: async (message: string, ...buttons: string[]) => notify(state.recorded.infos, message, buttons),
    withProgress: <T>(options: Progress["options"], task: (progress: object, token: object) => Promise<T>): Promise<T> => {
      const listeners: Handler[] = [];
      const token = {
        isCancellationRequested: false,
        onCancellationRequested: (listener: Handler) => (listeners.push(listener), disposable),
      };
      const entry: Progress = {
        options,
        reports: [],
        cancel() {
          token.isCancellationRequested = true;
          listeners.forEach((listener) => listener());
        },
      };
      state.recorded.progress.push(entry);
      return task({ report: (value: { message?: string }) => entry.reports.push(value) }, token);
    },
  },
  workspace: {
    get workspaceFolders() {
      return state.workspaceFolders;
    },
    getWorkspaceFolder: (uri: Uri) =>
      state.workspaceFolders.find((folder) => uri.fsPath === folder.uri.fsPath || uri.fsPath.startsWith(folder.uri.fsPath + "/")),
    getConfiguration: (section: string) => ({
      get: (key: string, fallback: unknown) => (section === "launch" && key === "configurations" ? state.launchConfigurations : fallback),
    }),
    openTextDocument: async (uri: Uri) => {
      const document = state.documents.get(uri.fsPath);
      if (document === undefined) throw new Error(`no document ${uri.fsPath}`);
      return document;
    },
    findFiles: async () => state.files.map((file) => Uri.file(file)),
    createFileSystemWatcher: (glob: string) => {
      const handlers = new Map<string, Handler>();
      state.recorded.watchers.push({ glob, handlers });
      return {
        onDidCreate: (handler: Handler) => (handlers.set("create", handler), disposable),
        onDidChange: (handler: Handler) => (handlers.set("change", handler), disposable),
        onDidDelete: (handler: Handler) => (handlers.set("delete", handler), disposable),
        dispose() {},
      };
    },
  },
};

/** A document for openTextDocument and the active editor. */
export function document(path: string, text: string, languageId = "lf"): FakeDocument {
  const lines = text.split("\n");
  const made = { uri: Uri.file(path), languageId, getText: () => text, lineAt: (line: number) => ({ text: lines[line] ?? "" }) };
  state.documents.set(path, made);
  return made;
}

/** A cancellation token that is never cancelled (or is, when asked). */
export function token(cancelled = false) {
  return { isCancellationRequested: cancelled, onCancellationRequested: () => disposable };
}

let installed = false;
/** Makes `require("vscode")` answer the fake (once per test process). */
export function install(): void {
  if (installed) return;
  installed = true;
  const moduleWithLoad = Module as unknown as { _load: (request: string, ...rest: unknown[]) => unknown };
  const originalLoad = moduleWithLoad._load;
  moduleWithLoad._load = function (request: string, ...rest: unknown[]) {
    if (request === "vscode") return fakeVscode;
    return originalLoad.call(this, request, ...rest);
  };
}
