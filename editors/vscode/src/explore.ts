// "Explore this state machine": runs `lfc explore FILE --format json --write-tests DIR` with
// the launch configuration the Run command uses for the file (launchForCommand: its world,
// parameter, machine, library path), shows each violation as an error and each piece of dead
// logic as a warning in Problems (the "lfc explore" collection), and offers "Debug this
// counterexample" on a violation: an `lf` debug session of the test file `--write-tests` wrote
// for it (launch attributes `test`, `testName`). The JSON-lines schema is in
// crates/lf-run/README.md ("lfc explore --format json"). The parts that need no VS Code (the
// command line, the JSON lines, the findings, the summary) are exported for the tests.
import { spawn } from "node:child_process";
import { createHash } from "node:crypto";
import * as fs from "node:fs";
import * as path from "node:path";
import * as vscode from "vscode";
import { serverEnvironment, type Settings } from "./cli";
import { launchForCommand } from "./debugger";
import { DEBUG_COMMAND_IDS, DEBUG_TYPE, expandVariables, type LaunchConfiguration } from "./launch";

/** The diagnostics' source and the collection's name. */
export const EXPLORE_SOURCE = "lfc explore";
/** The quick fix's command (not in the palette: it needs a counterexample). */
export const DEBUG_COUNTEREXAMPLE_COMMAND = "lfc.debugCounterexample";

/** How `lfc explore` is started for one file. */
export interface ExploreRun {
  /** What is explored: the launch's `program`. */
  program: string;
  args: string[];
  cwd: string;
  /** `--write-tests DIR`. */
  testsDirectory: string;
}

/**
 * The command line for a file and its launch configuration: `program`, `machine`, `world`,
 * `parameter` (an object as JSON, a file as `@FILE`), `libPath` and `maxTime` (the hang bound)
 * become `lfc explore`'s flags; variables are expanded and relative paths start from `cwd`.
 */
export function exploreRun(file: string, launch: LaunchConfiguration, workspaceFolder: string | undefined, testsDirectory: string): ExploreRun {
  const expand = (value: string) => expandVariables(value, file, workspaceFolder);
  const cwd = typeof launch.cwd === "string" && launch.cwd !== "" ? path.resolve(workspaceFolder ?? path.dirname(file), expand(launch.cwd)) : (workspaceFolder ?? path.dirname(file));
  const program = typeof launch.program === "string" ? path.resolve(cwd, expand(launch.program)) : file;
  const args = ["explore", program, "--format", "json", "--write-tests", testsDirectory];
  if (typeof launch.machine === "string" && launch.machine !== "") args.push("--machine", launch.machine);
  if (typeof launch.world === "string" && launch.world !== "") args.push("--world", expand(launch.world));
  if (typeof launch.parameter === "string" && launch.parameter !== "") {
    args.push("--param", `@${expand(launch.parameter)}`);
  } else if (typeof launch.parameter === "object" && launch.parameter !== null && Object.keys(launch.parameter).length > 0) {
    args.push("--param", JSON.stringify(launch.parameter));
  }
  for (const entry of ([] as unknown[]).concat(launch.libPath ?? [])) {
    if (typeof entry === "string" && entry !== "") args.push("--lib-path", expand(entry));
  }
  if (typeof launch.maxTime === "number") args.push("--max-time", String(launch.maxTime));
  return { program, args, cwd, testsDirectory };
}

/** A source position as `lfc explore` writes it (1-based; absent when unknown). */
export interface Place {
  file?: string;
  line?: number;
  column?: number;
}

export interface ExploreViolation extends Place {
  /** hang, error, result, property, … (kinds this extension does not know are shown as they are). */
  kind: string;
  message: string;
  state?: string;
  /** The choices that lead to it, described (`gripper.grasp call 1: error`). */
  choices: string[];
  /** The test file `--write-tests` wrote for it. */
  testFile?: string;
}

export interface ExploreDead extends Place {
  state: string;
  /** A port never taken; undefined for a state never activated. */
  port?: string;
}

export interface ExploreEnd {
  machine: string;
  runs: number;
  states: number;
  violations: number;
  dead: number;
  complete: boolean;
  /** Why the search stopped early, when it did. */
  incomplete?: string;
}

export interface ExploreOutput {
  violations: ExploreViolation[];
  dead: ExploreDead[];
  end?: ExploreEnd;
  /** The first line that is not a JSON object (1-based), if any: the output is not trusted. */
  malformed?: { line: number; text: string };
}

function text(value: unknown): string | undefined {
  return typeof value === "string" ? value : undefined;
}

function count(value: unknown): number {
  return typeof value === "number" && Number.isFinite(value) ? value : 0;
}

function place(object: Record<string, unknown>): Place {
  const line = typeof object.line === "number" && object.line >= 1 ? object.line : undefined;
  const column = typeof object.column === "number" && object.column >= 1 ? object.column : undefined;
  return { file: text(object.file), line, column };
}

/** One choice of a violation's `choices`, as a short phrase. */
export function describeChoice(choice: unknown): string {
  if (typeof choice !== "object" || choice === null) return String(choice);
  const c = choice as Record<string, unknown>;
  const chosen = (typeof c.chosen === "object" && c.chosen !== null ? c.chosen : {}) as Record<string, unknown>;
  const delay = typeof chosen.delay === "number" ? ` after ${chosen.delay} s` : "";
  if (c.point === "call") return `${String(c.service)}.${String(c.operation)} call ${String(c.call)}: ${String(chosen.status)}${delay}`;
  if (c.point === "stub") {
    const after = typeof chosen.after === "number" ? ` after ${chosen.after} s` : "";
    return `${String(c.state)} ends through ${String(chosen.port)}${after}`;
  }
  return String(c.point ?? "choice");
}

/** Reads the JSON lines of `lfc explore --format json`; kinds of lines it does not know are skipped. */
export function parseExploreOutput(stdout: string): ExploreOutput {
  const output: ExploreOutput = { violations: [], dead: [] };
  const lines = stdout.split(/\r?\n/);
  for (let i = 0; i < lines.length; i++) {
    const line = lines[i].trim();
    if (line === "") continue;
    let object: unknown;
    try {
      object = JSON.parse(line);
    } catch {
      object = undefined;
    }
    if (typeof object !== "object" || object === null || Array.isArray(object)) {
      output.malformed = { line: i + 1, text: line.length > 120 ? `${line.slice(0, 120)}…` : line };
      return output;
    }
    const o = object as Record<string, unknown>;
    if (o.kind === "violation") {
      output.violations.push({
        ...place(o),
        kind: text(o.violation) ?? "violation",
        message: text(o.message) ?? "",
        state: text(o.state),
        choices: Array.isArray(o.choices) ? o.choices.map(describeChoice) : [],
        testFile: text(o.test_file),
      });
    } else if (o.kind === "dead") {
      output.dead.push({ ...place(o), state: text(o.state) ?? "?", port: text(o.port) });
    } else if (o.kind === "end") {
      output.end = {
        machine: text(o.machine) ?? "",
        runs: count(o.runs),
        states: count(o.states),
        violations: count(o.violations),
        dead: count(o.dead),
        complete: o.complete === true,
        incomplete: text(o.incomplete),
      };
    }
  }
  return output;
}

/** One entry for Problems: a 0-based position in an absolute file. */
export interface Finding {
  file: string;
  line: number;
  character: number;
  severity: "error" | "warning";
  /** The violation's kind, or `dead`. */
  code: string;
  message: string;
  /** A violation's counterexample (a test file), when it was written. */
  testFile?: string;
}

/**
 * Violations and dead logic as Problems entries. Relative files are relative to the process's
 * `cwd`; a finding without a position sits on the first line of the explored program.
 */
export function findings(output: ExploreOutput, cwd: string, program: string): Finding[] {
  const at = (where: Place) => ({
    file: where.file !== undefined ? path.resolve(cwd, where.file) : program,
    line: where.line !== undefined ? where.line - 1 : 0,
    character: where.column !== undefined ? where.column - 1 : 0,
  });
  const result: Finding[] = output.violations.map((v) => {
    const state = v.state !== undefined ? ` in \`${v.state}\`` : "";
    const how = v.choices.length === 0 ? "in the world as written" : `after ${v.choices.join("; ")}`;
    return { ...at(v), severity: "error", code: v.kind, message: `${v.kind}${state}: ${v.message} (${how})`, testFile: v.testFile };
  });
  const bound = output.end?.complete === false ? "in the runs explored before the search stopped" : "in any explored run";
  for (const d of output.dead) {
    const what = d.port === undefined ? `state \`${d.state}\` is never activated` : `port \`${d.port}\` of \`${d.state}\` is never taken`;
    result.push({ ...at(d), severity: "warning", code: "dead", message: `dead logic: ${what} ${bound}` });
  }
  return result;
}

export interface ProcessEnd {
  code: number | null;
  signal: string | null;
  stderr: string;
}

export interface Summary {
  level: "information" | "warning" | "error";
  message: string;
}

function plural(n: number, word: string): string {
  return `${n} ${word}${n === 1 ? "" : "s"}`;
}

/** The first non-empty line of stderr, to name the cause in a message. */
function firstLine(stderr: string): string {
  return stderr.split(/\r?\n/).find((line) => line.trim() !== "")?.trim() ?? "no message on stderr";
}

/** What the user is told when `lfc explore` ends (exit 0 clean, 1 violations, 3 budget out, 2 usage/I/O). */
export function summarize(name: string, output: ExploreOutput, end: ProcessEnd): Summary {
  if (output.malformed !== undefined) {
    return { level: "error", message: `lfc explore ${name}: line ${output.malformed.line} of its output is not a JSON object: ${output.malformed.text} (see the lfc output).` };
  }
  if (end.signal !== null) {
    return { level: "error", message: `lfc explore ${name} was killed by ${end.signal}: ${firstLine(end.stderr)} (see the lfc output).` };
  }
  const e = output.end;
  if (e === undefined || ![0, 1, 3].includes(end.code ?? -1)) {
    if (end.code === 1) return { level: "error", message: `lfc explore ${name}: the checks refuse the search: ${firstLine(end.stderr)} (see the lfc output).` };
    return { level: "error", message: `lfc explore ${name} failed (exit ${String(end.code)}): ${firstLine(end.stderr)} (see the lfc output).` };
  }
  const covered = `${plural(e.runs, "run")}, ${plural(e.states, "state")}`;
  const dead = output.dead.length > 0 ? `, ${output.dead.length} dead` : "";
  if (output.violations.length > 0) {
    const stopped = e.complete ? "" : ` before the budget ran out (${e.incomplete ?? "incomplete"})`;
    return { level: "error", message: `lfc explore ${e.machine}: ${plural(output.violations.length, "violation")}${stopped} (${covered}${dead}).` };
  }
  if (end.code === 3 || !e.complete) {
    return { level: "warning", message: `lfc explore ${e.machine}: no violations so far, but the budget ran out (${e.incomplete ?? "incomplete"}) after ${covered}${dead}.` };
  }
  return { level: "information", message: `lfc explore ${e.machine}: no violations (${covered}${dead}).` };
}

/** The `name` of the first `[[test]]` in a test file (what `testName` selects), if it has one. */
export function testNameOf(testFileText: string): string | undefined {
  const match = /^\[\[test\]\][^]*?^name\s*=\s*("(?:[^"\\]|\\.)*")\s*$/m.exec(testFileText);
  if (match === null) return undefined;
  try {
    return JSON.parse(match[1]) as string;
  } catch {
    return undefined;
  }
}

/** The debug session of a counterexample: the test file's machine, parameter and world. */
export function counterexampleLaunch(run: ExploreRun, launch: LaunchConfiguration, testFile: string, testName: string | undefined): LaunchConfiguration {
  const config: LaunchConfiguration = {
    type: DEBUG_TYPE,
    request: "launch",
    name: `Debug ${testName ?? path.basename(testFile)}`,
    program: run.program,
    test: testFile,
    cwd: run.cwd,
  };
  if (testName !== undefined) config.testName = testName;
  if (launch.libPath !== undefined) config.libPath = launch.libPath;
  return config;
}

/** The end of the word at `character` (a name or a dotted path), for a visible squiggle. */
export function wordEnd(lineText: string, character: number): number {
  const match = /^[A-Za-z0-9_.]+/.exec(lineText.slice(character));
  return character + (match !== null ? match[0].length : 1);
}

/** What the extension gives the explorer (extension.ts). */
export interface ExploreHost {
  /** The lfc binary, or undefined after telling the user. */
  lfcPath(): string | undefined;
  settings(workspaceFolder: string | undefined): Settings;
  env: NodeJS.ProcessEnv;
  /** The folder whose `explore/` subfolders receive the counterexample tests. */
  storageDirectory(): string;
  /** The lfc output channel: a line, and showing it. */
  log(line: string): void;
  showOutput(): void;
}

/** What one search left behind: its findings and how to debug its counterexamples. */
interface Result {
  run: ExploreRun;
  launch: LaunchConfiguration;
  folder: vscode.WorkspaceFolder | undefined;
  findings: Finding[];
}

function lineOf(file: string, line: number): string {
  try {
    return fs.readFileSync(file, "utf8").split(/\r?\n/)[line] ?? "";
  } catch {
    return "";
  }
}

/** The command, the Problems entries and the quick fix. */
export class Explorer implements vscode.CodeActionProvider {
  readonly diagnostics = vscode.languages.createDiagnosticCollection(EXPLORE_SOURCE);
  /** By explored program: a new search of a program replaces only its own findings. */
  private readonly results = new Map<string, Result>();
  /** The searches under way, by program. */
  private readonly running = new Map<string, { cancel(): void }>();

  constructor(private readonly host: ExploreHost) {}

  /** The folder for one program's tests: readable name, unique by path. */
  testsDirectory(program: string): string {
    const hash = createHash("sha256").update(program).digest("hex").slice(0, 12);
    return path.join(this.host.storageDirectory(), "explore", `${path.basename(program, path.extname(program))}-${hash}`);
  }

  /** Runs the search for the command's file; resolves with what the user was told. */
  async explore(argument: unknown): Promise<Summary | undefined> {
    const target = await launchForCommand("Explore this state machine", argument, true);
    if (target === undefined) return undefined;
    const lfc = this.host.lfcPath();
    if (lfc === undefined) return undefined;
    const file = target.document.uri.fsPath;
    const folder = target.folder?.uri.fsPath;
    const run = exploreRun(file, target.config, folder, this.testsDirectory(file));
    // A search of the same program still running is superseded (it ends as cancelled), and the
    // counterexamples of an earlier search must not be mistaken for this one's.
    this.running.get(run.program)?.cancel();
    fs.rmSync(run.testsDirectory, { recursive: true, force: true });
    fs.mkdirSync(run.testsDirectory, { recursive: true });
    const name = path.basename(run.program);
    this.host.log(`Running ${lfc} ${run.args.join(" ")} (in ${run.cwd}).`);
    const ended = await vscode.window.withProgress(
      { location: vscode.ProgressLocation.Notification, title: `lfc explore ${name}`, cancellable: true },
      (progress, token) => {
        progress.report({ message: "searching every world the world allows…" });
        return this.spawnExplore(lfc, run, serverEnvironment(this.host.settings(folder), folder, this.host.env), token);
      },
    );
    if (ended.cancelled) {
      this.host.log(`lfc explore ${name}: cancelled.`);
      return { level: "information", message: `lfc explore ${name}: cancelled.` };
    }
    if (ended.stderr.trim() !== "") this.host.log(ended.stderr.trimEnd());
    const output = parseExploreOutput(ended.stdout);
    const summary = ended.spawnError !== undefined ? { level: "error" as const, message: `lfc explore ${name} did not start (${lfc} in ${run.cwd}): ${ended.spawnError}` } : summarize(name, output, ended);
    this.host.log(summary.message);
    if (summary.level === "error" && output.end === undefined) {
      this.tell(summary, "Show Output");
      return summary;
    }
    const found = findings(output, run.cwd, run.program);
    this.results.set(run.program, { run, launch: target.config, folder: target.folder, findings: found });
    this.publish();
    this.tell(summary, ...(found.length > 0 ? ["Show Problems"] : []));
    return summary;
  }

  /** The summary as a notification of its level, with buttons that open where the details are. */
  private tell(summary: Summary, ...actions: string[]): void {
    const shown =
      summary.level === "error"
        ? vscode.window.showErrorMessage(summary.message, ...actions)
        : summary.level === "warning"
          ? vscode.window.showWarningMessage(summary.message, ...actions)
          : vscode.window.showInformationMessage(summary.message, ...actions);
    void Promise.resolve(shown).then((choice) => {
      if (choice === "Show Problems") void vscode.commands.executeCommand("workbench.actions.view.problems");
      else if (choice === "Show Output") this.host.showOutput();
    });
  }

  private spawnExplore(
    lfc: string,
    run: ExploreRun,
    env: NodeJS.ProcessEnv,
    token: vscode.CancellationToken,
  ): Promise<ProcessEnd & { stdout: string; cancelled: boolean; spawnError?: string }> {
    return new Promise((resolve) => {
      const child = spawn(lfc, run.args, { cwd: run.cwd, env, stdio: ["ignore", "pipe", "pipe"] });
      let stdout = "";
      let stderr = "";
      let cancelled = false;
      let spawnError: string | undefined;
      const search = {
        cancel: () => {
          cancelled = true;
          child.kill();
        },
      };
      this.running.set(run.program, search);
      const cancellation = token.onCancellationRequested(search.cancel);
      child.stdout.on("data", (chunk: Buffer) => (stdout += chunk.toString("utf8")));
      child.stderr.on("data", (chunk: Buffer) => (stderr += chunk.toString("utf8")));
      child.on("error", (error) => (spawnError = error.message));
      child.on("close", (code, signal) => {
        cancellation.dispose();
        if (this.running.get(run.program) === search) this.running.delete(run.program);
        resolve({ code, signal, stdout, stderr, cancelled, spawnError });
      });
    });
  }

  /** Every result's findings into the collection, grouped by file. */
  private publish(): void {
    const byFile = new Map<string, vscode.Diagnostic[]>();
    for (const result of this.results.values()) {
      for (const finding of result.findings) {
        const end = wordEnd(lineOf(finding.file, finding.line), finding.character);
        const diagnostic = new vscode.Diagnostic(
          new vscode.Range(finding.line, finding.character, finding.line, end),
          finding.message,
          finding.severity === "error" ? vscode.DiagnosticSeverity.Error : vscode.DiagnosticSeverity.Warning,
        );
        diagnostic.source = EXPLORE_SOURCE;
        diagnostic.code = finding.code;
        const list = byFile.get(finding.file) ?? [];
        list.push(diagnostic);
        byFile.set(finding.file, list);
      }
    }
    this.diagnostics.clear();
    for (const [file, list] of byFile) this.diagnostics.set(vscode.Uri.file(file), list);
  }

  /** The counterexample behind a diagnostic of this collection (matched by file, line and message). */
  private counterexample(file: string, diagnostic: vscode.Diagnostic): { result: Result; testFile: string } | undefined {
    if (diagnostic.source !== EXPLORE_SOURCE) return undefined;
    for (const result of this.results.values()) {
      const finding = result.findings.find(
        (f) => f.file === file && f.line === diagnostic.range.start.line && f.message === diagnostic.message && f.testFile !== undefined,
      );
      if (finding?.testFile !== undefined && fs.existsSync(finding.testFile)) return { result, testFile: finding.testFile };
    }
    return undefined;
  }

  provideCodeActions(document: vscode.TextDocument, _range: vscode.Range, context: vscode.CodeActionContext): vscode.CodeAction[] {
    const actions: vscode.CodeAction[] = [];
    for (const diagnostic of context.diagnostics) {
      const found = this.counterexample(document.uri.fsPath, diagnostic);
      if (found === undefined) continue;
      const testName = testNameOf(fs.readFileSync(found.testFile, "utf8"));
      const config = counterexampleLaunch(found.result.run, found.result.launch, found.testFile, testName);
      const debug = new vscode.CodeAction("Debug this counterexample", vscode.CodeActionKind.QuickFix);
      debug.diagnostics = [diagnostic];
      debug.isPreferred = true;
      debug.command = { title: debug.title, command: DEBUG_COUNTEREXAMPLE_COMMAND, arguments: [config, found.result.folder?.uri] };
      const open = new vscode.CodeAction("Open the counterexample test", vscode.CodeActionKind.QuickFix);
      open.diagnostics = [diagnostic];
      open.command = { title: open.title, command: "vscode.open", arguments: [vscode.Uri.file(found.testFile)] };
      actions.push(debug, open);
    }
    return actions;
  }

  dispose(): void {
    for (const search of this.running.values()) search.cancel();
    this.diagnostics.dispose();
  }
}

/** The command, the quick fix and its command; extension.ts adds them to its subscriptions. */
export function registerExplore(host: ExploreHost): { explorer: Explorer; disposables: vscode.Disposable[] } {
  const explorer = new Explorer(host);
  const disposables: vscode.Disposable[] = [
    explorer,
    vscode.commands.registerCommand(DEBUG_COMMAND_IDS.explore, (uri?: unknown) => explorer.explore(uri)),
    vscode.commands.registerCommand(DEBUG_COUNTEREXAMPLE_COMMAND, (config: LaunchConfiguration, folder?: vscode.Uri) =>
      vscode.debug.startDebugging(folder !== undefined ? vscode.workspace.getWorkspaceFolder(folder) : undefined, config as vscode.DebugConfiguration),
    ),
    vscode.languages.registerCodeActionsProvider({ language: "lf", scheme: "file" }, explorer, {
      providedCodeActionKinds: [vscode.CodeActionKind.QuickFix],
    }),
  ];
  return { explorer, disposables };
}
