// The Test Explorer (testExplorer.ts) against a stand-in for `vscode`, running the real
// `lfc test --format json` ($LFC_BIN or lfc on PATH; those tests are skipped without one) over
// `examples/` and over a copy of it with a failing test, a broken test file and a broken source.
import { realLfc, skipWithoutLfc } from "./realLfc";
import assert from "node:assert/strict";
import { chmodSync, cpSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { after, beforeEach, describe, it } from "node:test";
import { testKey } from "../src/testing";
import { CoverageStore } from "../src/coverage";
import {
  BranchCoverage,
  DeclarationCoverage,
  FileCoverage,
  Location,
  Position,
  StatementCoverage,
  Uri,
  install,
  reset,
  state,
  token,
  type TestController,
  type TestItem,
} from "./fakeVscode";
import { repoRoot } from "./textmate";

install();
// eslint-disable-next-line @typescript-eslint/no-require-imports
const { TestExplorer } = require("../src/testExplorer") as typeof import("../src/testExplorer");

const lfc = realLfc;
const noLfc = skipWithoutLfc();

const settings = { libraryPath: [], pushTarget: "", pushToken: "" };
const temporary: string[] = [];
after(() => temporary.forEach((directory) => rmSync(directory, { recursive: true, force: true })));

/** A copy of examples/ to change freely. */
function examplesCopy(): string {
  const directory = mkdtempSync(join(tmpdir(), "lfc-test-explorer-"));
  temporary.push(directory);
  cpSync(join(repoRoot, "examples"), directory, { recursive: true });
  return directory;
}

const testFiles = (workspace: string) => [
  join(workspace, "motion_lib", "tests", "motion_lib.toml"),
  join(workspace, "pick_and_place", "tests", "arm_only.toml"),
  join(workspace, "pick_and_place", "tests", "pick_and_place.toml"),
  join(workspace, "pick_and_place", "tests", "world.toml"),
];

/** The explorer over `workspace`, discovered; `binary` null: no lfc found. */
async function explorer(workspace: string, binary: string | null = lfc ?? null, coverage?: CoverageStore): Promise<TestController> {
  state.workspaceFolders = [{ uri: Uri.file(workspace), name: "examples" }];
  state.files = testFiles(workspace);
  new TestExplorer({ lfcPath: () => binary ?? undefined, settings: () => settings, env: process.env, coverage });
  const controller = state.recorded.controllers[0];
  await controller.resolveHandler?.();
  return controller;
}

function item(controller: TestController, file: string, name?: string): TestItem {
  const fileItem = controller.items.get(file);
  assert.ok(fileItem !== undefined, `no item for ${file}`);
  if (name === undefined) return fileItem;
  const test = fileItem.children.get(testKey(file, name));
  assert.ok(test !== undefined, `no test "${name}" in ${file}`);
  return test;
}

async function run(controller: TestController, include?: TestItem[], profileIndex = 0) {
  const profile = controller.profiles[profileIndex];
  await profile.handler({ include, exclude: [] }, token());
  return controller.runs[controller.runs.length - 1];
}

describe("Test Explorer", () => {
  beforeEach(() => reset());

  it("lists the examples' test files and their tests at their [[test]] lines", async () => {
    const workspace = join(repoRoot, "examples");
    const controller = await explorer(workspace);
    assert.equal(controller.id, "lfc");
    const files = controller.items.all().map((file) => file.label).sort();
    // arm_only.toml and world.toml are worlds the tests share, not test files.
    assert.deepEqual(files, ["motion_lib/tests/motion_lib.toml", "pick_and_place/tests/pick_and_place.toml"]);
    const test = item(controller, join(workspace, "pick_and_place", "tests", "pick_and_place.toml"), "picks the part and places it");
    assert.equal(test.range?.start.line, 3);
    // VS Code joins the ids of nested items with NUL: ours must not hold one.
    assert.ok(controller.items.all().every((file) => !file.id.includes("\0") && file.children.all().every((t) => !t.id.includes("\0"))));
    assert.equal(test.uri?.fsPath, join(workspace, "pick_and_place", "tests", "pick_and_place.toml"));
    const count = controller.items.all().reduce((sum, file) => sum + file.children.size, 0);
    assert.equal(count, 12);
    assert.deepEqual(
      controller.profiles.map((profile) => [profile.label, profile.kind, profile.isDefault]),
      [
        ["Run", 1, true],
        ["Run with Coverage", 3, true],
      ],
    );
    assert.deepEqual(state.recorded.watchers.map((watcher) => watcher.glob), ["**/tests/**/*.toml"]);
  });

  it("follows edits and deletions of test files", async () => {
    const workspace = examplesCopy();
    const controller = await explorer(workspace);
    const file = join(workspace, "motion_lib", "tests", "motion_lib.toml");
    writeFileSync(file, '[[test]]\nname = "only one now"\nmachine = "grip"\n');
    state.recorded.watchers[0].handlers.get("change")?.(Uri.file(file));
    assert.deepEqual(item(controller, file).children.all().map((test) => test.label), ["only one now"]);
    state.recorded.watchers[0].handlers.get("delete")?.(Uri.file(file));
    assert.equal(controller.items.get(file), undefined);
  });

  it("runs every test with the real lfc test and reports each one", { skip: noLfc }, async () => {
    const workspace = join(repoRoot, "examples");
    const controller = await explorer(workspace);
    const testRun = await run(controller);
    assert.ok(testRun.ended);
    const verdicts = testRun.verdicts();
    assert.equal(verdicts.size, 12);
    assert.deepEqual([...new Set([...verdicts.values()].map((verdict) => verdict.kind))], ["passed"], testRun.output);
    // One lfc test per bundle, in the workspace folder.
    const commands = testRun.output.split("\r\n").filter((line) => line.startsWith("$ lfc"));
    assert.deepEqual(commands.sort(), [
      `$ lfc test ${join(workspace, "motion_lib")} --format json --color never`,
      `$ lfc test ${join(workspace, "pick_and_place")} --format json --color never`,
    ]);
  });

  it("runs with coverage: every .lf file reached, its counts and details, and the diagram's overlay", { skip: noLfc }, async () => {
    const workspace = examplesCopy();
    const store = new CoverageStore();
    let changes = 0;
    store.onChange(() => (changes += 1));
    const controller = await explorer(workspace, lfc ?? null, store);
    const profile = controller.profiles[1];
    // One test of the app (the part is never dropped) and every test of the library.
    const file = join(workspace, "pick_and_place", "tests", "pick_and_place.toml");
    const one = item(controller, file, "picks the part and places it");
    const motion = item(controller, join(workspace, "motion_lib", "tests", "motion_lib.toml"));
    const testRun = await run(controller, [one, motion], 1);
    assert.equal([...testRun.verdicts().values()].filter((verdict) => verdict.kind === "passed").length, 6, testRun.output);
    const commands = testRun.output.split("\r\n").filter((line) => line.startsWith("$ lfc"));
    assert.ok(commands.every((command) => command.includes("--coverage=json --coverage-out ")), commands.join("\n"));
    const byName = new Map(testRun.coverage.map((coverage) => [coverage.uri.fsPath, coverage]));
    const app = join(workspace, "pick_and_place", "sources", "pick_and_place.lf");
    assert.deepEqual([...byName.keys()].sort(), [
      join(workspace, "motion_lib", "sources", "grip.lf"),
      join(workspace, "motion_lib", "sources", "move_to.lf"),
      join(workspace, "motion_lib", "sources", "wait_time.lf"),
      app,
    ]);
    // Both bundles' runs reach the library: one FileCoverage per file, their counts added.
    const appCoverage = byName.get(app) as FileCoverage;
    assert.deepEqual({ ...appCoverage.declarationCoverage }, { covered: 6, total: 6 });
    assert.ok(appCoverage.branchCoverage !== undefined && appCoverage.branchCoverage.covered < appCoverage.branchCoverage.total);
    assert.ok(appCoverage.statementCoverage.covered < appCoverage.statementCoverage.total, JSON.stringify(appCoverage));
    const details = ((await profile.loadDetailedCoverage?.(testRun, appCoverage, token())) ?? []) as object[];
    const statements = details.filter((detail): detail is StatementCoverage => detail instanceof StatementCoverage);
    const declarations = details.filter((detail): detail is DeclarationCoverage => detail instanceof DeclarationCoverage);
    assert.deepEqual(
      declarations.map((d) => d.name),
      ["pick_and_place", "pick_and_place.approach", "pick_and_place.pick", "pick_and_place.lift", "pick_and_place.place", "pick_and_place.watch_grip"],
    );
    // watch_grip (line 65) is a statement whose branch `port dropped` (line 66, column 5) was never taken.
    const watch = statements.find((s) => (s.location as Position).line === 64);
    const dropped = watch?.branches.find((b: BranchCoverage) => b.label === "port dropped");
    assert.equal(watch?.executed, 1);
    assert.deepEqual([dropped?.executed, (dropped?.location as Position).line, (dropped?.location as Position).character], [0, 65, 4]);
    // The action that reports the drop (line 78) never ran; its Lua line (79) neither.
    assert.ok(statements.some((s) => (s.location as Position).line === 77 && s.executed === 0));
    assert.ok(statements.some((s) => (s.location as Position).line === 78 && s.executed === 0));
    // The library's files add both bundles' runs: grip ran in the app's test and in its own.
    const grip = byName.get(join(workspace, "motion_lib", "sources", "grip.lf")) as FileCoverage;
    const gripDetails = ((await profile.loadDetailedCoverage?.(testRun, grip, token())) ?? []) as object[];
    const gripState = gripDetails.find((d): d is DeclarationCoverage => d instanceof DeclarationCoverage && d.name === "grip");
    assert.ok(gripState !== undefined && gripState.executed > 2, JSON.stringify(gripState));
    // The diagram view gets the same run.
    assert.equal(changes, 1);
    const overlay = store.overlayFor(app);
    assert.equal(overlay?.states["pick_and_place.watch_grip"], 1);
    assert.deepEqual(
      overlay?.ports.find(([state, port]) => state === "pick_and_place.watch_grip" && port === "dropped"),
      ["pick_and_place.watch_grip", "dropped", 0],
    );
  });

  it("runs one test through --filter", { skip: noLfc }, async () => {
    const workspace = join(repoRoot, "examples");
    const controller = await explorer(workspace);
    const file = join(workspace, "pick_and_place", "tests", "pick_and_place.toml");
    const test = item(controller, file, "an empty grip ends in Error before placing");
    const testRun = await run(controller, [test]);
    assert.deepEqual([...testRun.verdicts().entries()].map(([id, verdict]) => [id, verdict.kind]), [[test.id, "passed"]]);
    assert.match(testRun.output, /--filter pick_and_place\/tests\/pick_and_place\.toml: an empty grip ends in Error before placing/);
  });

  it("runs one file of a bundle with several through --filter", { skip: noLfc }, async () => {
    const workspace = examplesCopy();
    const extra = join(workspace, "motion_lib", "tests", "extra.toml");
    writeFileSync(extra, '[[test]]\nname = "wait_time again"\nmachine = "wait_time"\nparameter = { seconds = 1 }\n[test.expect]\nport = "expired"\n');
    const controller = await explorer(workspace);
    state.files.push(extra);
    await controller.resolveHandler?.();
    const fileRun = await run(controller, [item(controller, join(workspace, "motion_lib", "tests", "motion_lib.toml"))]);
    assert.equal(fileRun.verdicts().size, 5);
    assert.ok([...fileRun.verdicts().values()].every((verdict) => verdict.kind === "passed"), fileRun.output);
    assert.match(fileRun.output, /--filter motion_lib\/tests\/motion_lib\.toml: \r\n/);
    const bundleRun = await run(controller, [item(controller, extra), item(controller, join(workspace, "motion_lib", "tests", "motion_lib.toml"))]);
    assert.equal(bundleRun.verdicts().size, 6);
    assert.ok([...bundleRun.verdicts().values()].every((verdict) => verdict.kind === "passed"), bundleRun.output);
    assert.doesNotMatch(bundleRun.output, /--filter/);
  });

  it("shows failed expectations at the test and a run-time error at its .lf line", { skip: noLfc }, async () => {
    const workspace = examplesCopy();
    const file = join(workspace, "pick_and_place", "tests", "pick_and_place.toml");
    // The time-out test now expects another result; the one without a gripper expects a port
    // (it still stops with a run-time error at grip.lf:30:7).
    const text = readFileSync(file, "utf8")
      .replace('result = { error_cause = "move_to: timed out" }', 'result = { error_cause = "something else" }')
      .replace("error = \"the world does not define operation `grasp` of service `gripper`\"", 'port = "Success"');
    writeFileSync(file, text);
    const controller = await explorer(workspace);
    const testRun = await run(controller, [item(controller, file)]);
    const verdicts = testRun.verdicts();
    const timedOut = verdicts.get(item(controller, file, "an arm that never arrives times out").id);
    assert.equal(timedOut?.kind, "failed");
    assert.match(timedOut?.messages?.[0].message ?? "", /something else/);
    const at = timedOut?.messages?.[0].location as Location;
    assert.equal(at.uri.fsPath, file);
    const noGripper = verdicts.get(item(controller, file, "a cell without a gripper service stops with a run-time error").id);
    assert.equal(noGripper?.kind, "failed");
    const errorAt = noGripper?.messages?.find((message) => message.message.startsWith("run-time error:"));
    assert.ok(errorAt !== undefined, JSON.stringify(noGripper?.messages));
    assert.match(errorAt.message, /does not define operation `grasp` of service `gripper`/);
    const place = errorAt.location as Location;
    assert.equal(place.uri.fsPath, join(workspace, "motion_lib", "sources", "grip.lf"));
    assert.deepEqual(place.range as Position, new Position(29, 6));
    assert.match(testRun.output, /FAIL an arm that never arrives times out/);
  });

  it("marks the tests of an unreadable test file as errored with lfc's message", { skip: noLfc }, async () => {
    const workspace = examplesCopy();
    const file = join(workspace, "motion_lib", "tests", "motion_lib.toml");
    writeFileSync(file, readFileSync(file, "utf8").replace('machine = "grip"', 'machine = "grip"\nmachien = "typo"'));
    const controller = await explorer(workspace);
    const testRun = await run(controller, [item(controller, file)]);
    const verdicts = [...testRun.verdicts().values()];
    assert.equal(verdicts.length, 5);
    for (const verdict of verdicts) {
      assert.equal(verdict.kind, "errored");
      assert.match(verdict.messages?.[0].message ?? "", /machien/);
    }
  });

  it("reports the check errors of a bundle that does not compile", { skip: noLfc }, async () => {
    const workspace = examplesCopy();
    const source = join(workspace, "motion_lib", "sources", "grip.lf");
    writeFileSync(source, readFileSync(source, "utf8").replace('port success child("close").port("held")', "port success"));
    const controller = await explorer(workspace);
    const testRun = await run(controller, [item(controller, join(workspace, "motion_lib", "tests", "motion_lib.toml"))]);
    const verdicts = [...testRun.verdicts().values()];
    assert.equal(verdicts.length, 5);
    for (const verdict of verdicts) {
      assert.equal(verdict.kind, "errored");
      assert.match(verdict.messages?.[0].message ?? "", /lfc test motion_lib exited with 1/);
      assert.match(verdict.messages?.[0].message ?? "", /grip\.lf:3:/);
    }
  });

  it("errs every test when lfc is missing or answers something else", async () => {
    const workspace = join(repoRoot, "examples");
    let controller = await explorer(workspace, null);
    let testRun = await run(controller);
    assert.equal(testRun.verdicts().size, 12);
    assert.ok([...testRun.verdicts().values()].every((verdict) => verdict.kind === "errored" && /lfc was not found/.test(verdict.messages?.[0].message ?? "")));

    reset();
    const directory = mkdtempSync(join(tmpdir(), "lfc-fake-"));
    temporary.push(directory);
    const fake = join(directory, "lfc");
    writeFileSync(fake, "#!/bin/sh\necho 'PASS something'\necho '1 passed, 0 failed'\n");
    chmodSync(fake, 0o755);
    controller = await explorer(workspace, fake);
    testRun = await run(controller, [item(controller, join(workspace, "motion_lib", "tests", "motion_lib.toml"))]);
    const verdicts = [...testRun.verdicts().values()];
    assert.equal(verdicts.length, 5);
    assert.ok(verdicts.every((verdict) => verdict.kind === "errored" && /line 1 is not JSON: PASS something/.test(verdict.messages?.[0].message ?? "")));
  });
});
