// evaluatable.ts: the expression a debug hover sends for the mouse position.
import assert from "node:assert/strict";
import { describe, it } from "node:test";
import { evaluatableExpression } from "../src/evaluatable";

/** The expression for the mouse on the `nth` occurrence of `word` in `line`. */
function at(line: string, word: string, nth = 1): string | undefined {
  let column = -1;
  for (let i = 0; i < nth; i++) column = line.indexOf(word, column + 1);
  assert.ok(column >= 0, `${word} in ${line}`);
  const range = evaluatableExpression(line, column + Math.floor(word.length / 2));
  if (range !== undefined) assert.equal(line.slice(range.start, range.end), range.expression);
  return range?.expression;
}

describe("evaluatableExpression", () => {
  it("takes the whole access path that ends at the word", () => {
    const line = '    setResult({ width = child("close").result.width })';
    assert.equal(at(line, "width", 2), 'child("close").result.width');
    assert.equal(at(line, "result"), 'child("close").result');
    assert.equal(at(line, "width", 1), "width");
    const service = '  port failed service("arm").operation("move").status == "error"';
    assert.equal(at(service, "status"), 'service("arm").operation("move").status');
    assert.equal(at(service, "operation"), 'service("arm").operation');
    assert.equal(at("  } where { pose: parameter.pose; }", "pose", 2), "parameter.pose");
    assert.equal(at("local x = grasp . result [1] . width", "width"), "grasp . result [1] . width");
    assert.equal(at('x = t[f("]")].y', "y"), 't[f("]")].y');
  });

  it("offers nothing over strings, numbers, keywords and operators", () => {
    const line = 'port held result ~= nil and child("close").port("held") == 1.5';
    assert.equal(at(line, "close"), undefined);
    assert.equal(at(line, "nil"), undefined);
    assert.equal(at(line, "and"), undefined);
    assert.equal(at(line, "1.5"), undefined);
    assert.equal(evaluatableExpression(line, line.indexOf("~")), undefined);
    assert.equal(evaluatableExpression(line, 500), undefined);
  });

  it("stops at concatenation and at unbalanced brackets", () => {
    assert.equal(at('print(a .. b.c)', "c"), "b.c");
    assert.equal(at("x = ).y", "y"), "y");
    assert.equal(at("(a).b", "b"), "b");
  });
});
