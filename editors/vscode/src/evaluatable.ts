// What a debug hover evaluates in a `.lf` file: the whole access path under the mouse, e.g.
// `child("close").result.width` or `service("gripper").operation("grasp").status` when the
// mouse is on `width` or `status`, and `parameter.pose` on `pose` — not just the word, which
// is what VS Code sends without a provider. Pure, so it is unit-tested; debugger.ts registers it.

export interface ExpressionRange {
  /** 0-based columns on the line, end exclusive. */
  start: number;
  end: number;
  expression: string;
}

const WORD = /[A-Za-z0-9_]/;
const KEYWORDS = new Set(["and", "or", "not", "nil", "true", "false", "if", "then", "else", "elseif", "end", "local", "function", "return", "for", "while", "do", "repeat", "until", "in"]);

/** The index of the bracket that opens the one closing at `close`, skipping strings; -1 if none. */
function openingBracket(line: string, close: number): number {
  const pairs: Record<string, string> = { ")": "(", "]": "[" };
  const stack: string[] = [];
  for (let i = close; i >= 0; i--) {
    const c = line[i];
    if (c === '"' || c === "'") {
      // Strings inside calls are short literals: jump to the opening quote.
      const open = line.lastIndexOf(c, i - 1);
      if (open < 0) return -1;
      i = open;
      continue;
    }
    if (c === ")" || c === "]") stack.push(pairs[c]);
    else if (c === "(" || c === "[") {
      if (stack.pop() !== c) return -1;
      if (stack.length === 0) return i;
    }
  }
  return -1;
}

/**
 * The expression to evaluate for the mouse at `column` (0-based) of `line`: the identifier
 * there, extended left over `.name`, `[…]` and call arguments `(…)` of the path it ends.
 * Undefined over anything that is not a name (operators, strings, numbers, keywords).
 */
export function evaluatableExpression(line: string, column: number): ExpressionRange | undefined {
  if (column < 0 || column >= line.length || !WORD.test(line[column])) return undefined;
  let start = column;
  while (start > 0 && WORD.test(line[start - 1])) start--;
  let end = column + 1;
  while (end < line.length && WORD.test(line[end])) end++;
  const word = line.slice(start, end);
  if (/^[0-9]/.test(word) || KEYWORDS.has(word)) return undefined;
  // Inside a string literal? Count the quotes before the word.
  const before = line.slice(0, start);
  if ((before.split('"').length - 1) % 2 === 1 || (before.split("'").length - 1) % 2 === 1) return undefined;
  // Walk left: `.name`, `name(...)`, `name[...]`.
  for (;;) {
    let i = start - 1;
    while (i >= 0 && line[i] === " ") i--;
    if (i < 0 || line[i] !== ".") break;
    if (i > 0 && line[i - 1] === ".") break; // `..` is Lua's concatenation
    i--;
    while (i >= 0 && line[i] === " ") i--;
    while (i >= 0 && (line[i] === ")" || line[i] === "]")) {
      const open = openingBracket(line, i);
      if (open < 0) return { start, end, expression: line.slice(start, end) };
      i = open - 1;
      while (i >= 0 && line[i] === " ") i--;
    }
    let nameStart = i + 1;
    while (nameStart > 0 && WORD.test(line[nameStart - 1])) nameStart--;
    if (nameStart > i) break; // no name before the dot
    start = nameStart;
  }
  return { start, end, expression: line.slice(start, end) };
}
