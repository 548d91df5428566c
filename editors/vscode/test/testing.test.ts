// testing.ts: the tests a file declares, the lfc test command line, and the JSON report.
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import { join } from "node:path";
import { describe, it } from "node:test";
import { declaredTests, displayPath, isTestFile, parseTestReport, testInvocation, testKey, testLabel } from "../src/testing";
import { repoRoot } from "./textmate";

describe("declaredTests", () => {
  it("names each [[test]] table by its own name key, at its header line", () => {
    const text = [
      'world = "world.toml"', //           1
      "", //                                2
      "[[test]]", //                        3
      'name = "first"', //                  4
      'machine = "m"', //                   5
      "[test.expect]", //                   6
      'port = "Success"', //                7
      "", //                                8
      "  [[test]]  ", //                    9
      "machine = 'm'", //                  10
      "name = 'literal \\n stays'", //      11
      "[[test]]", //                       12
      "[test.expect]", //                  13
      'name = "a key of expect, not the test"', // 14
      "[[test]]", //                       15
      'name = "esc\\"aped \\u00e9\\t"  # comment', // 16
    ].join("\n");
    assert.deepEqual(declaredTests(text), [
      { name: "first", line: 3 },
      { name: "literal \\n stays", line: 9 },
      { name: 'esc"aped é\t', line: 15 },
    ]);
  });

  it("reads the examples' test files as lfc test numbers them", () => {
    const file = join(repoRoot, "examples", "pick_and_place", "tests", "pick_and_place.toml");
    const tests = declaredTests(readFileSync(file, "utf8"));
    assert.ok(tests.length >= 6);
    assert.deepEqual(tests[0], { name: "picks the part and places it", line: 4 });
    assert.ok(tests.every((test, i) => i === 0 || test.line > tests[i - 1].line));
  });

  it("tells test files from shared worlds", () => {
    assert.ok(isTestFile("[[test]]\nname = 'x'"));
    assert.ok(!isTestFile(readFileSync(join(repoRoot, "examples", "pick_and_place", "tests", "world.toml"), "utf8")));
  });
});

describe("the lfc test command line", () => {
  const settings = { libraryPath: ["libs"], pushTarget: "", pushToken: "" };

  it("runs one bundle as JSON, in the workspace folder, with the library path", () => {
    const invocation = testInvocation(settings, "/ws", "/ws/app", undefined, {});
    assert.deepEqual(invocation.args, ["test", "/ws/app", "--format", "json", "--color", "never"]);
    assert.equal(invocation.cwd, "/ws");
    assert.deepEqual(invocation.env, { LFC_LIB_PATH: "/ws/libs" });
  });

  it("filters on the label lfc test prints", () => {
    assert.equal(testLabel("/ws/app/tests/a.toml", "works", "/ws"), "app/tests/a.toml: works");
    assert.equal(displayPath("/elsewhere/a.toml", "/ws"), "/elsewhere/a.toml");
    const invocation = testInvocation(settings, "/ws", "/ws/app", "app/tests/a.toml: works", {});
    assert.deepEqual(invocation.args.slice(-2), ["--filter", "app/tests/a.toml: works"]);
  });
});

describe("parseTestReport", () => {
  const report = [
    '{"file":"app/tests/a.toml","line":4,"name":"passes","passed":true,"failures":[],"end":{"t":3.504,"step":3504,"kind":"end","outcome":"port","port":"Success","result":null}}',
    '{"file":"app/tests/a.toml","line":9,"name":"fails","passed":false,"failures":["expected port `Error`, got `Success`"],"end":{"t":1.0,"outcome":"port","port":"Success"}}',
    '{"file":"app/tests/a.toml","line":20,"name":"errs","passed":false,"failures":["run-time error"],"end":{"t":1.001,"outcome":"error","error":{"message":"the world does not define operation `grasp` of service `gripper`","kind":"undefined","state":"app.pick","file":"lib/sources/grip.lf","line":30,"column":7}}}',
    '{"file":"/abs/broken.toml","passed":false,"failures":["/abs/broken.toml:3:1: unknown key `nme`"]}',
    '{"summary":{"passed":1,"failed":3}}',
    "",
  ].join("\n");

  it("reads each test, its end and a run-time error's place", () => {
    const parsed = parseTestReport(report, "/ws");
    assert.deepEqual(parsed.summary, { passed: 1, failed: 3 });
    assert.equal(parsed.outcomes.length, 4);
    assert.deepEqual(parsed.outcomes[0], {
      file: "/ws/app/tests/a.toml",
      name: "passes",
      line: 4,
      passed: true,
      failures: [],
      outcome: "port",
      port: "Success",
      virtualSeconds: 3.504,
    });
    assert.deepEqual(parsed.outcomes[1].failures, ["expected port `Error`, got `Success`"]);
    assert.deepEqual(parsed.outcomes[2].error, {
      message: "the world does not define operation `grasp` of service `gripper`",
      file: "/ws/lib/sources/grip.lf",
      line: 30,
      column: 7,
    });
    assert.deepEqual(parsed.outcomes[3], { file: "/abs/broken.toml", passed: false, failures: ["/abs/broken.toml:3:1: unknown key `nme`"] });
    assert.equal(testKey(parsed.outcomes[0].file, "passes"), testKey("/ws/app/tests/../tests/a.toml", "passes"));
  });

  it("refuses output that is not the report", () => {
    assert.throws(() => parseTestReport("PASS a.toml:3 works\n1 passed, 0 failed\n", "/ws"), /line 1 is not JSON: PASS/);
    assert.throws(() => parseTestReport('{"file":"a.toml","passed":true}\n', "/ws"), /without its summary line/);
    assert.throws(() => parseTestReport('[1]\n{"summary":{"passed":0,"failed":0}}', "/ws"), /line 1 is not an object/);
    assert.throws(() => parseTestReport('{"name":"x"}\n', "/ws"), /no "file" and "passed"/);
  });
});
