// `lfc test` for the Test Explorer, without VS Code: finding the tests in a test file, the
// command line that runs some of them, and reading its `--format json` report (one object per
// test, then `{"summary": …}`; see crates/lf-run/README.md and crates/lfc/src/commands/test.rs).
import * as path from "node:path";
import { libraryEnvironment, type Invocation, type Settings } from "./cli";

/** A `[[test]]` table of a test file. */
export interface DeclaredTest {
  name: string;
  /** 1-based line of its `[[test]]` header: the `line` that `lfc test` reports. */
  line: number;
}

/** Reads a TOML basic ("…") or literal ('…') string at the start of `text`. */
function tomlString(text: string): string | undefined {
  if (text.startsWith("'")) {
    const end = text.indexOf("'", 1);
    return end < 0 ? undefined : text.slice(1, end);
  }
  if (!text.startsWith('"')) return undefined;
  let value = "";
  for (let i = 1; i < text.length; i++) {
    const c = text[i];
    if (c === '"') return value;
    if (c !== "\\") {
      value += c;
      continue;
    }
    const escape = text[++i];
    const simple: Record<string, string> = { n: "\n", t: "\t", r: "\r", b: "\b", f: "\f", '"': '"', "\\": "\\" };
    if (escape in simple) value += simple[escape];
    else if (escape === "u" || escape === "U") {
      const digits = escape === "u" ? 4 : 8;
      const code = Number.parseInt(text.slice(i + 1, i + 1 + digits), 16);
      if (Number.isNaN(code)) return undefined;
      value += String.fromCodePoint(code);
      i += digits;
    } else return undefined;
  }
  return undefined;
}

/**
 * The tests a file declares: each `[[test]]` header with the `name` key of its own table (keys
 * before the next table header; `[test.expect]` and the like are sub-tables). A test without a
 * readable name is left out here; `lfc test` reports the file as broken when it runs.
 */
export function declaredTests(text: string): DeclaredTest[] {
  const tests: DeclaredTest[] = [];
  let current: { line: number } | undefined;
  text.split(/\r?\n/).forEach((raw, index) => {
    const line = raw.trim();
    if (line === "[[test]]") {
      current = { line: index + 1 };
      return;
    }
    if (line.startsWith("[")) {
      current = undefined;
      return;
    }
    const match = /^name\s*=\s*(.*)$/.exec(line);
    if (current !== undefined && match !== null) {
      const name = tomlString(match[1]);
      if (name !== undefined) tests.push({ name, line: current.line });
      current = undefined;
    }
  });
  return tests;
}

/** Is this file a test file (a `[[test]]` table, as `lfc test` decides)? */
export function isTestFile(text: string): boolean {
  return text.split(/\r?\n/).some((line) => line.trim() === "[[test]]");
}

/** The label `lfc test` filters on and prints: `<file relative to cwd>: <name>`. */
export function testLabel(file: string, name: string, cwd: string): string {
  return `${displayPath(file, cwd)}: ${name}`;
}

/** The path as lfc prints it: relative to its working directory when inside it, else as is. */
export function displayPath(file: string, cwd: string): string {
  const relative = path.relative(cwd, file);
  return relative !== "" && !relative.startsWith("..") && !path.isAbsolute(relative) ? relative : file;
}

/**
 * `lfc test BUNDLE --format json [--filter TEXT]` in the workspace folder. The filter is a
 * substring of `file: name`, so one file's tests are `"<file>: "` and one test is its label.
 */
export function testInvocation(
  settings: Settings,
  workspaceFolder: string,
  bundleDirectory: string,
  filter: string | undefined,
  inherited: NodeJS.ProcessEnv,
): Invocation {
  const args = ["test", bundleDirectory, "--format", "json", "--color", "never"];
  if (filter !== undefined) args.push("--filter", filter);
  return {
    title: `lfc test ${path.basename(bundleDirectory)}`,
    args,
    cwd: workspaceFolder,
    env: libraryEnvironment(settings, workspaceFolder, inherited),
  };
}

/** Where a run-time error happened, as the `end` object of a report line gives it. */
export interface ErrorPlace {
  message: string;
  file?: string;
  line?: number;
  column?: number;
}

/** One test's outcome; `name`/`line` are missing for a test file that could not be read. */
export interface TestOutcome {
  /** Absolute path of the test file. */
  file: string;
  name?: string;
  line?: number;
  passed: boolean;
  failures: string[];
  /** The end of the run: `port`, `timeout` or `error`, with virtual time `t` in seconds. */
  outcome?: string;
  port?: string;
  virtualSeconds?: number;
  error?: ErrorPlace;
}

export interface TestReport {
  outcomes: TestOutcome[];
  summary: { passed: number; failed: number };
}

function isObject(value: unknown): value is Record<string, unknown> {
  return typeof value === "object" && value !== null && !Array.isArray(value);
}

/**
 * Reads `lfc test --format json` output. Paths are made absolute against the working
 * directory. Throws with the offending line when the output is not that format (an older
 * lfc, or a crash); stdout without a summary line means the run did not finish.
 */
export function parseTestReport(stdout: string, cwd: string): TestReport {
  const outcomes: TestOutcome[] = [];
  let summary: TestReport["summary"] | undefined;
  stdout.split(/\r?\n/).forEach((text, index) => {
    if (text.trim() === "") return;
    let value: unknown;
    try {
      value = JSON.parse(text);
    } catch {
      throw new Error(`lfc test --format json: line ${index + 1} is not JSON: ${text.slice(0, 200)}`);
    }
    if (!isObject(value)) throw new Error(`lfc test --format json: line ${index + 1} is not an object`);
    if (isObject(value.summary)) {
      summary = { passed: Number(value.summary.passed), failed: Number(value.summary.failed) };
      return;
    }
    if (typeof value.file !== "string" || typeof value.passed !== "boolean") {
      throw new Error(`lfc test --format json: line ${index + 1} has no "file" and "passed": ${text.slice(0, 200)}`);
    }
    const outcome: TestOutcome = {
      file: path.resolve(cwd, value.file),
      passed: value.passed,
      failures: Array.isArray(value.failures) ? value.failures.map(String) : [],
    };
    if (typeof value.name === "string") outcome.name = value.name;
    if (typeof value.line === "number") outcome.line = value.line;
    const end = value.end;
    if (isObject(end)) {
      if (typeof end.outcome === "string") outcome.outcome = end.outcome;
      if (typeof end.port === "string") outcome.port = end.port;
      if (typeof end.t === "number") outcome.virtualSeconds = end.t;
      if (isObject(end.error) && typeof end.error.message === "string") {
        const error: ErrorPlace = { message: end.error.message };
        if (typeof end.error.file === "string") error.file = path.resolve(cwd, end.error.file);
        if (typeof end.error.line === "number") error.line = end.error.line;
        if (typeof end.error.column === "number") error.column = end.error.column;
        outcome.error = error;
      }
    }
    outcomes.push(outcome);
  });
  if (summary === undefined) throw new Error("lfc test --format json ended without its summary line");
  return { outcomes, summary };
}

/**
 * The key of a test in the explorer and in a report: file and name. (Not joined with NUL:
 * VS Code separates the ids of nested test items with it.)
 */
export function testKey(file: string, name: string): string {
  return JSON.stringify([path.resolve(file), name]);
}
