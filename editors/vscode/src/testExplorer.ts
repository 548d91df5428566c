// `lfc test` in VS Code's Test Explorer: a TestController whose items are the `[[test]]` tables
// of the bundles' `tests/**/*.toml` files, run by `lfc test BUNDLE --format json`; the "Run with
// Coverage" profile adds `--coverage=json` and hands the files to VS Code's coverage API (the
// gutters and the coverage view) and to the diagram view. Reading the files and the reports is
// testing.ts and coverage.ts; this file talks to `vscode` and runs the process.
import { spawn } from "node:child_process";
import * as fs from "node:fs";
import * as os from "node:os";
import * as path from "node:path";
import * as vscode from "vscode";
import { bundleFolderOf, type Settings } from "./cli";
import { coverageArgs, readCoverage, type CoverageStore, type FileCoverageData } from "./coverage";
import { declaredTests, isTestFile, parseTestReport, testInvocation, testKey, testLabel, type TestOutcome } from "./testing";

export interface TestExplorerHost {
  /** The lfc binary (the language server's lookup), or undefined after telling the user. */
  lfcPath(): string | undefined;
  settings(workspaceFolder: string | undefined): Settings;
  env: NodeJS.ProcessEnv;
  /** Where the last coverage run goes, for the diagram view. */
  coverage?: CoverageStore;
}

type Place = vscode.Position | vscode.Range;
/**
 * VS Code's coverage API (1.88 and newer). The extension builds against older types and
 * supports older VS Code, so it is declared here and looked up at run time.
 */
interface CoverageApi {
  TestCoverageCount: new (covered: number, total: number) => object;
  FileCoverage: new (uri: vscode.Uri, statements: object, branches?: object, declarations?: object) => object;
  StatementCoverage: new (executed: number, location: Place, branches?: object[]) => object;
  BranchCoverage: new (executed: number, location?: Place, label?: string) => object;
  DeclarationCoverage: new (name: string, executed: number, location: Place) => object;
}

function coverageApi(): CoverageApi | undefined {
  const api = vscode as unknown as Partial<CoverageApi>;
  const complete = api.TestCoverageCount && api.FileCoverage && api.StatementCoverage && api.BranchCoverage && api.DeclarationCoverage;
  return complete ? (api as CoverageApi) : undefined;
}

type CoverageRun = vscode.TestRun & { addCoverage?(coverage: object): void };
type CoverageProfile = vscode.TestRunProfile & {
  loadDetailedCoverage?: (run: vscode.TestRun, coverage: object, token: vscode.CancellationToken) => Promise<object[]>;
};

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
  /** The statements, branches and declarations of each FileCoverage a run added. */
  private readonly details = new WeakMap<object, object[]>();

  constructor(private readonly host: TestExplorerHost) {
    this.controller = vscode.tests.createTestController("lfc", "Lingua Franka (lfc test)");
    this.controller.resolveHandler = async (item) => {
      if (item === undefined) await this.discoverAll();
    };
    this.controller.refreshHandler = () => this.discoverAll();
    this.controller.createRunProfile("Run", vscode.TestRunProfileKind.Run, (request, token) => this.run(request, token), true);
    const api = coverageApi();
    if (api !== undefined) {
      const profile: CoverageProfile = this.controller.createRunProfile(
        "Run with Coverage",
        vscode.TestRunProfileKind.Coverage,
        (request, token) => this.run(request, token, api),
        true,
      );
      profile.loadDetailedCoverage = async (_run, coverage) => this.details.get(coverage) ?? [];
    }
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

  async run(request: vscode.TestRunRequest, token: vscode.CancellationToken, coverage?: CoverageApi): Promise<void> {
    const run = this.controller.createTestRun(request);
    // One report per bundle run, added up at the end (a library reached from two bundles).
    const reports: { text: string; cwd: string }[] | undefined = coverage !== undefined ? [] : undefined;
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
        await this.runBundle(run, binary, group.folder, group.bundle, group.tests, token, reports);
      }
      if (token.isCancellationRequested) tests.forEach((test) => run.skipped(test));
      if (coverage !== undefined && reports !== undefined && reports.length > 0) this.addCoverage(run, coverage, reports);
    } finally {
      run.end();
    }
  }

  /** The reports' files as VS Code coverage, and as the diagram view's overlay. */
  private addCoverage(run: CoverageRun, api: CoverageApi, reports: { text: string; cwd: string }[]): void {
    let files: FileCoverageData[];
    try {
      files = readCoverage(reports);
    } catch (error) {
      run.appendOutput(terminalText(`lfc coverage: ${error instanceof Error ? error.message : String(error)}\n`));
      return;
    }
    const at = (place: { line: number; character: number }) => new vscode.Position(place.line, place.character);
    const count = (c: { covered: number; total: number }) => new api.TestCoverageCount(c.covered, c.total);
    for (const file of files) {
      const coverage = new api.FileCoverage(vscode.Uri.file(file.file), count(file.statementCount), count(file.branchCount), count(file.declarationCount));
      const statements = file.statements.map(
        (s) => new api.StatementCoverage(s.executed, at(s.place), s.branches.map((b) => new api.BranchCoverage(b.executed, at(b.place), b.label))),
      );
      const declarations = file.declarations.map((d) => new api.DeclarationCoverage(d.name, d.executed, at(d.place)));
      this.details.set(coverage, [...statements, ...declarations]);
      run.addCoverage?.(coverage);
    }
    this.host.coverage?.set(files);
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
    reports?: { text: string; cwd: string }[],
  ): Promise<void> {
    const invocation = testInvocation(this.host.settings(folder), folder, bundle, this.filterFor(folder, bundle, tests), this.host.env);
    const report = reports !== undefined ? path.join(fs.mkdtempSync(path.join(os.tmpdir(), "lfc-coverage-")), "coverage.json") : undefined;
    if (report !== undefined) invocation.args.push(...coverageArgs(report));
    try {
      await this.runInvocation(run, binary, folder, bundle, tests, token, invocation);
      if (report !== undefined && fs.existsSync(report)) reports?.push({ text: fs.readFileSync(report, "utf8"), cwd: invocation.cwd });
    } finally {
      if (report !== undefined) fs.rmSync(path.dirname(report), { recursive: true, force: true });
    }
  }

  private async runInvocation(
    run: vscode.TestRun,
    binary: string,
    folder: string,
    bundle: string,
    tests: vscode.TestItem[],
    token: vscode.CancellationToken,
    invocation: ReturnType<typeof testInvocation>,
  ): Promise<void> {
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
