// The real TextMate engine VS Code uses (vscode-textmate + vscode-oniguruma), loaded with our
// grammar and, for the embedded HTML, the HTML/CSS/JavaScript grammars that VS Code ships
// (from the tm-grammars package; test-only).
import { readFileSync } from "node:fs";
import { join } from "node:path";
import * as oniguruma from "vscode-oniguruma";
import * as vsctm from "vscode-textmate";

export const extensionRoot = join(__dirname, "..", "..");
export const repoRoot = join(extensionRoot, "..", "..");

function grammarPath(scopeName: string): string | undefined {
  const tm = join(extensionRoot, "node_modules", "tm-grammars", "grammars");
  switch (scopeName) {
    case "source.lf":
      return join(extensionRoot, "syntaxes", "lf.tmLanguage.json");
    case "text.html.basic":
      return join(tm, "html.json");
    case "source.css":
      return join(tm, "css.json");
    case "source.js":
      return join(tm, "javascript.json");
    default:
      return undefined;
  }
}

let registry: Promise<vsctm.Registry> | undefined;

function loadRegistry(): Promise<vsctm.Registry> {
  const wasm = readFileSync(join(extensionRoot, "node_modules", "vscode-oniguruma", "release", "onig.wasm"));
  const onigLib = oniguruma.loadWASM(new Uint8Array(wasm)).then(() => ({
    createOnigScanner: (patterns: string[]) => new oniguruma.OnigScanner(patterns),
    createOnigString: (text: string) => new oniguruma.OnigString(text),
  }));
  return Promise.resolve(
    new vsctm.Registry({
      onigLib,
      loadGrammar: async (scopeName) => {
        const path = grammarPath(scopeName);
        if (path === undefined) return null;
        return vsctm.parseRawGrammar(readFileSync(path, "utf8"), path);
      },
    }),
  );
}

export async function lfGrammar(): Promise<vsctm.IGrammar> {
  registry ??= loadRegistry();
  const grammar = await (await registry).loadGrammar("source.lf");
  if (grammar === null) throw new Error("source.lf did not load");
  return grammar;
}

export interface Token {
  line: number;
  text: string;
  scopes: string[];
}

export interface Tokenized {
  tokens: Token[];
  /** Depth of the rule stack after the last line: 1 when every region opened was closed. */
  finalDepth: number;
}

export async function tokenize(text: string): Promise<Tokenized> {
  const grammar = await lfGrammar();
  let state: vsctm.StateStack = vsctm.INITIAL;
  const tokens: Token[] = [];
  text.split(/\r?\n/).forEach((line, index) => {
    const result = grammar.tokenizeLine(line, state);
    for (const token of result.tokens) {
      tokens.push({
        line: index + 1,
        text: line.slice(token.startIndex, token.endIndex),
        scopes: token.scopes,
      });
    }
    state = result.ruleStack;
  });
  return { tokens, finalDepth: state.depth };
}

/** The tokens whose text is exactly `text` (in order). */
export function find(tokens: Token[], text: string): Token[] {
  return tokens.filter((token) => token.text === text);
}

/** One line per source line: each token as `text⟦scope scope⟧`, `source.lf` left out. */
export function scopeSnapshot(tokens: Token[]): string {
  const lines: string[] = [];
  let current = 0;
  let parts: string[] = [];
  const flush = () => {
    if (current > 0) lines.push(`${current}: ${parts.join(" ")}`);
  };
  for (const token of tokens) {
    if (token.line !== current) {
      flush();
      current = token.line;
      parts = [];
    }
    if (token.text.trim() === "" && token.scopes.length === 1) continue;
    const scopes = token.scopes.filter((scope) => scope !== "source.lf").join(" ");
    parts.push(`${JSON.stringify(token.text)}⟦${scopes}⟧`);
  }
  flush();
  return lines.join("\n") + "\n";
}
