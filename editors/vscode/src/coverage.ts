// Coverage for the Test Explorer's "Run with Coverage", without VS Code: reading the
// `coverage.json` that `lfc test --coverage json` writes (the book's reference/coverage.md,
// schema docs/book/src/reference/coverage.schema.json) into what VS Code's coverage API shows per file, and the overlay
// the diagram view asks `lfc lsp` to draw. testExplorer.ts turns these into vscode objects.
import * as path from "node:path";

/** 0-based line and character, as VS Code positions are. */
export interface Place {
  line: number;
  character: number;
}

export interface BranchData {
  executed: number;
  place: Place;
  label: string;
}

export interface StatementData {
  executed: number;
  place: Place;
  branches: BranchData[];
}

export interface DeclarationData {
  name: string;
  executed: number;
  place: Place;
}

export interface Count {
  covered: number;
  total: number;
}

/** One `.lf` file's coverage: the details VS Code loads on demand, and their counts. */
export interface FileCoverageData {
  /** Absolute path. */
  file: string;
  statements: StatementData[];
  declarations: DeclarationData[];
  statementCount: Count;
  branchCount: Count;
  declarationCount: Count;
  /** For the diagram: activations by state path, and [state, port, times taken]. */
  overlay: DiagramCoverage;
}

/** The `coverage` parameter of `lfc/stateMachineDiagram` (crates/lf-lsp's DiagramCoverage). */
export interface DiagramCoverage {
  states: Record<string, number>;
  ports: [string, string, number][];
}

interface Item {
  kind: string;
  state: string;
  line: number;
  column: number;
  count: number;
  port?: string;
  part?: string;
  outcome?: boolean;
  lua_line?: number;
}

function isItem(value: unknown): value is Item {
  const item = value as Item;
  return (
    typeof item === "object" &&
    item !== null &&
    typeof item.kind === "string" &&
    typeof item.state === "string" &&
    typeof item.line === "number" &&
    typeof item.column === "number" &&
    typeof item.count === "number"
  );
}

const place = (item: Item): Place => ({ line: item.line - 1, character: item.column - 1 });
const count = (covered: number, total: number): Count => ({ covered, total });

/**
 * The statements, branches and declarations of one file's items:
 * - each state is a declaration (its path) and a statement at its name whose branches are its
 *   ports (taken or not);
 * - each condition is a statement whose two branches are its outcomes, true and false;
 * - scripts, `where`s and Lua lines are statements.
 */
function fileData(file: string, items: Item[]): FileCoverageData {
  const statements: StatementData[] = [];
  const declarations: DeclarationData[] = [];
  const states = new Map<string, StatementData>();
  const conditions = new Map<string, StatementData>();
  const overlay: DiagramCoverage = { states: {}, ports: [] };
  let branches = 0;
  let branchesTaken = 0;
  const branch = (owner: StatementData, item: Item, label: string) => {
    owner.branches.push({ executed: item.count, place: place(item), label });
    branches += 1;
    if (item.count > 0) branchesTaken += 1;
  };
  for (const item of items) {
    if (item.kind === "state") {
      const statement = { executed: item.count, place: place(item), branches: [] };
      states.set(item.state, statement);
      statements.push(statement);
      declarations.push({ name: item.state, executed: item.count, place: place(item) });
      overlay.states[item.state] = item.count;
    }
  }
  for (const item of items) {
    if (item.kind === "port") {
      overlay.ports.push([item.state, item.port ?? "", item.count]);
      const owner = states.get(item.state);
      if (owner !== undefined) branch(owner, item, `port ${item.port ?? ""}`);
    } else if (item.kind === "condition") {
      const key = `${item.line}:${item.column}`;
      let statement = conditions.get(key);
      if (statement === undefined) {
        statement = { executed: 0, place: place(item), branches: [] };
        conditions.set(key, statement);
        statements.push(statement);
      }
      statement.executed += item.count;
      branch(statement, item, item.outcome ? "true" : "false");
    } else if (item.kind !== "state") {
      statements.push({ executed: item.count, place: place(item), branches: [] });
    }
  }
  const covered = (list: { executed: number }[]) => list.filter((entry) => entry.executed > 0).length;
  return {
    file,
    statements,
    declarations,
    statementCount: count(covered(statements), statements.length),
    branchCount: count(branchesTaken, branches),
    declarationCount: count(covered(declarations), declarations.length),
    overlay,
  };
}

/** One item's identity across reports (everything but its counts). */
function identity(item: Item): string {
  return JSON.stringify([item.kind, item.state, item.line, item.column, item.part, item.port, item.outcome, item.lua_line]);
}

/**
 * Reads coverage.json reports (one per `lfc test` run, each with the folder it ran in, from
 * which its relative paths are) and adds their counts per file: a library file that two bundles'
 * tests reach gets both. Compiled machines (no file) are left out: VS Code shows coverage on
 * files. Throws when a text is not a coverage.json of this version.
 */
export function readCoverage(reports: { text: string; cwd: string }[]): FileCoverageData[] {
  const files = new Map<string, Map<string, Item>>();
  for (const { text, cwd } of reports) {
    const document = JSON.parse(text) as { version?: unknown; files?: unknown };
    if (document === null || typeof document !== "object" || document.version !== 1 || !Array.isArray(document.files)) {
      throw new Error("not a coverage.json of `lfc test --coverage json` (version 1)");
    }
    for (const entry of document.files as { file?: unknown; items?: unknown }[]) {
      if (typeof entry?.file !== "string" || !Array.isArray(entry.items)) continue;
      const file = path.resolve(cwd, entry.file);
      const items = files.get(file) ?? new Map<string, Item>();
      files.set(file, items);
      for (const item of entry.items.filter(isItem)) {
        const key = identity(item);
        const known = items.get(key);
        if (known === undefined) items.set(key, { ...item });
        else known.count += item.count;
      }
    }
  }
  return [...files].map(([file, items]) => fileData(file, [...items.values()]));
}

/** The last coverage run's files, for the diagram view; listeners hear of every new run. */
export class CoverageStore {
  private byFile = new Map<string, FileCoverageData>();
  private readonly listeners: (() => void)[] = [];

  set(files: FileCoverageData[]): void {
    this.byFile = new Map(files.map((file) => [file.file, file]));
    this.listeners.forEach((listener) => listener());
  }

  /** The overlay of `file` (absolute path), when the last run reached it. */
  overlayFor(file: string): DiagramCoverage | undefined {
    return this.byFile.get(path.resolve(file))?.overlay;
  }

  onChange(listener: () => void): { dispose(): void } {
    this.listeners.push(listener);
    return { dispose: () => void this.listeners.splice(this.listeners.indexOf(listener), 1) };
  }
}

/** The arguments that add coverage to an `lfc test` invocation, writing to `out`. */
export function coverageArgs(out: string): string[] {
  return ["--coverage=json", "--coverage-out", out];
}
