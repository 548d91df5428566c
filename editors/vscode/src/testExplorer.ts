// `lfc test` in VS Code's Test Explorer: a TestController whose items are the `[[test]]` tables
// of the bundles' `tests/**/*.toml` files, run by `lfc test BUNDLE --format json`. Reading the
// files and the report is testing.ts; this file talks to `vscode` and runs the process.
import { spawn } from "node:child_process";
import * as fs from "node:fs";
import * as path from "node:path";
import * as vscode from "vscode";
import { bundleFolderOf, type Settings } from "./cli";
import { declaredTests, isTestFile, parseTestReport, testInvocation, testKey, testLabel, type TestOutcome } from "./testing";

export interface TestExplorerHost {
  /** The lfc binary (the language server's lookup), or undefined after telling the user. */
  lfcPath(): string | undefined;
  settings(workspaceFolder: string | undefined): Settings;
  env: NodeJS.ProcessEnv;
}

export const TEST_FILES_GLOB = "**/tests/**/*.toml";
const EXCLUDED = "**/{node_modules,target,.git}/**";

interface ProcessResult {
  code: number | null;
  stdout: string;
  stderr: string;
  /** Set when the process could not be started. */
  spawnError?: string;
}

/** Runs lfc to its end (or until cancelled), collecting its output. */
function runLfc(
  binary: string,
  args: string[],
  cwd: string,
  env: NodeJS.ProcessEnv,
  token: vscode.CancellationToken,
): Promise<ProcessResult> {
  return new Promise((resolve) => {
    const child = spawn(binary, args, { cwd, env, stdio: ["ignore", "pipe", "pipe"] });
    let stdout = "";
    let stderr = "";
    child.stdout.on("data", (chunk: Buffer) => (stdout += chunk.toString()));
    child.stderr.on("data", (chunk: Buffer) => (stderr += chunk.toString()));
    const cancelled = token.onCancellationRequested(() => child.kill());
    child.on("error", (error) => {
      cancelled.dispose();
      resolve({ code: null, stdout, stderr, spawnError: error.message });
    });
    child.on("close", (code) => {
      cancelled.dispose();
      resolve({ code, stdout, stderr });
    });
  });
}

/** CRLF line ends, which the test output terminal needs. */
function terminalText(text: string): string {
  return text.replace(/\r?\n/g, "\r\n");
}

export class TestExplorer implements vscode.Disposable {
  readonly controller: vscode.TestController;
  private readonly disposables: vscode.Disposable[] = [];

  constructor(private readonly host: TestExplorerHost) {
    this.controller = vscode.tests.createTestController("lfc", "Lingua Franka (lfc test)");
    this.controller.resolveHandler = async (item) => {
      if (item === undefined) await this.discoverAll();
    };
    this.controller.refreshHandler = () => this.discoverAll();
    this.controller.createRunProfile("Run", vscode.TestRunProfileKind.Run, (request, token) => this.run(request, token), true);
    const watcher = vscode.workspace.createFileSystemWatcher(TEST_FILES_GLOB);
    watcher.onDidCreate((uri) => this.readFile(uri));
    watcher.onDidChange((uri) => this.readFile(uri));
    watcher.onDidDelete((uri) => this.controller.items.delete(uri.fsPath));
    this.disposables.push(watcher, this.controller);
  }

  dispose(): void {
    this.disposables.forEach((disposable) => disposable.dispose());
  }

  /** Finds every test file of the workspace (the explorer's first look, and Refresh). */
  async discoverAll(): Promise<void> {
    const uris = await vscode.workspace.findFiles(TEST_FILES_GLOB, EXCLUDED);
    const seen = new Set<string>();
    for (const uri of uris) {
      if (this.readFile(uri)) seen.add(uri.fsPath);
    }
    this.controller.items.forEach((item) => {
      if (!seen.has(item.id)) this.controller.items.delete(item.id);
    });
  }

  /** (Re)reads one file into the tree; false when it is not a test file (or is gone). */
  readFile(uri: vscode.Uri): boolean {
    let text: string;
    try {
      text = fs.readFileSync(uri.fsPath, "utf8");
    } catch {
      this.controller.items.delete(uri.fsPath);
      return false;
    }
    if (!isTestFile(text)) {
      this.controller.items.delete(uri.fsPath);
      return false;
    }
    const folder = vscode.workspace.getWorkspaceFolder(uri)?.uri.fsPath;
    const label = folder !== undefined ? path.relative(folder, uri.fsPath) : path.basename(uri.fsPath);
    const fileItem = this.controller.createTestItem(uri.fsPath, label, uri);
    const children = declaredTests(text).map((test) => {
      const item = this.controller.createTestItem(testKey(uri.fsPath, test.name), test.name, uri);
      item.range = new vscode.Range(test.line - 1, 0, test.line - 1, "[[test]]".length);
      return item;
    });
    fileItem.children.replace(children);
    this.controller.items.add(fileItem);
    return true;
  }

  /** The tests a request names: files stand for their tests; everything when it names none. */
  private requestedTests(request: vscode.TestRunRequest): vscode.TestItem[] {
    const excluded = new Set((request.exclude ?? []).map((item) => item.id));
    const roots: vscode.TestItem[] = [];
    if (request.include !== undefined) roots.push(...request.include);
    else this.controller.items.forEach((item) => roots.push(item));
    const tests: vscode.TestItem[] = [];
    const visit = (item: vscode.TestItem) => {
      if (excluded.has(item.id)) return;
      if (item.children.size === 0 && item.parent !== undefined) tests.push(item);
      item.children.forEach(visit);
    };
    roots.forEach(visit);
    return tests;
  }

  async run(request: vscode.TestRunRequest, token: vscode.CancellationToken): Promise<void> {
    const run = this.controller.createTestRun(request);
    try {
      const tests = this.requestedTests(request);
      tests.forEach((test) => run.enqueued(test));
      const binary = this.host.lfcPath();
      if (binary === undefined) {
        const message = new vscode.TestMessage("lfc was not found: set lfc.path or put lfc on PATH.");
        tests.forEach((test) => run.errored(test, message));
        return;
      }
      // One `lfc test` per bundle; the filter narrows it to one test or one file when it can.
      const groups = new Map<string, { folder: string; bundle: string; tests: vscode.TestItem[] }>();
      for (const test of tests) {
        const file = test.uri?.fsPath ?? "";
        const folder = vscode.workspace.getWorkspaceFolder(vscode.Uri.file(file))?.uri.fsPath ?? path.dirname(file);
        const bundle = bundleFolderOf(file, folder, (candidate) => fs.existsSync(candidate));
        if (bundle === undefined) {
          run.errored(test, new vscode.TestMessage(`${file} is not inside a bundle (no manifest.json above it), so lfc test does not run it.`));
          continue;
        }
        const group = groups.get(bundle) ?? { folder, bundle, tests: [] };
        group.tests.push(test);
        groups.set(bundle, group);
      }
      for (const group of groups.values()) {
        if (token.isCancellationRequested) break;
        await this.runBundle(run, binary, group.folder, group.bundle, group.tests, token);
      }
      if (token.isCancellationRequested) tests.forEach((test) => run.skipped(test));
    } finally {
      run.end();
    }
  }

  /** Every test of the tree whose file lies in `bundle`'s `tests/` folder. */
  private bundleTestCount(bundle: string): number {
    let count = 0;
    const prefix = path.join(bundle, "tests") + path.sep;
    this.controller.items.forEach((file) => {
      if (file.uri?.fsPath.startsWith(prefix)) count += file.children.size;
    });
    return count;
  }

  /** The narrowest `--filter` that runs exactly these tests of `bundle`, if one does. */
  private filterFor(folder: string, bundle: string, tests: vscode.TestItem[]): string | undefined {
    if (tests.length === this.bundleTestCount(bundle)) return undefined;
    if (tests.length === 1) {
      const test = tests[0];
      return testLabel(test.uri?.fsPath ?? "", test.label, folder);
    }
    const files = new Set(tests.map((test) => test.uri?.fsPath));
    const [file] = [...files];
    const all = tests[0]?.parent?.children.size;
    if (files.size === 1 && file !== undefined && all === tests.length) return testLabel(file, "", folder);
    return undefined;
  }

  private async runBundle(
    run: vscode.TestRun,
    binary: string,
    folder: string,
    bundle: string,
    tests: vscode.TestItem[],
    token: vscode.CancellationToken,
  ): Promise<void> {
    const invocation = testInvocation(this.host.settings(folder), folder, bundle, this.filterFor(folder, bundle, tests), this.host.env);
    tests.forEach((test) => run.started(test));
    run.appendOutput(terminalText(`$ lfc ${invocation.args.join(" ")}\n`));
    const result = await runLfc(binary, invocation.args, invocation.cwd, { ...this.host.env, ...invocation.env }, token);
    if (token.isCancellationRequested) return;
    if (result.stderr !== "") run.appendOutput(terminalText(result.stderr));
    const fail = (text: string) => tests.forEach((test) => run.errored(test, new vscode.TestMessage(text)));
    if (result.spawnError !== undefined) return fail(`${binary} did not start: ${result.spawnError}`);
    let outcomes: TestOutcome[];
    try {
      outcomes = parseTestReport(result.stdout, folder).outcomes;
    } catch (error) {
      // No report: the bundle did not check (diagnostics on stderr) or lfc broke.
      const why = result.stderr.trim() !== "" ? result.stderr.trim() : String(error instanceof Error ? error.message : error);
      return fail(`lfc test ${path.basename(bundle)} exited with ${result.code}:\n${why}`);
    }
    const byKey = new Map(outcomes.filter((o) => o.name !== undefined).map((o) => [testKey(o.file, o.name as string), o]));
    const broken = new Map(outcomes.filter((o) => o.name === undefined).map((o) => [o.file, o]));
    for (const test of tests) {
      const file = test.uri?.fsPath ?? "";
      const outcome = byKey.get(test.id);
      if (outcome === undefined) {
        const brokenFile = broken.get(path.resolve(file));
        const why = brokenFile !== undefined ? brokenFile.failures.join("\n") : "lfc test did not report this test (was the file changed since it was read?).";
        run.errored(test, new vscode.TestMessage(why));
        continue;
      }
      if (outcome.passed) {
        run.passed(test);
        continue;
      }
      run.appendOutput(terminalText(`FAIL ${test.label}\n${outcome.failures.map((f) => `  ${f}\n`).join("")}`));
      run.failed(test, this.messages(test, outcome));
    }
  }

  /** One message per failed expectation at the test, and one at a run-time error's place. */
  private messages(test: vscode.TestItem, outcome: TestOutcome): vscode.TestMessage[] {
    const here = test.uri !== undefined && test.range !== undefined ? new vscode.Location(test.uri, test.range) : undefined;
    const messages = (outcome.failures.length > 0 ? outcome.failures : ["failed"]).map((failure) => {
      const message = new vscode.TestMessage(failure);
      message.location = here;
      return message;
    });
    const error = outcome.error;
    if (error?.file !== undefined && error.line !== undefined) {
      const message = new vscode.TestMessage(`run-time error: ${error.message}`);
      const column = Math.max(0, (error.column ?? 1) - 1);
      message.location = new vscode.Location(vscode.Uri.file(error.file), new vscode.Position(error.line - 1, column));
      messages.push(message);
    }
    return messages;
  }
}
