// explore.ts: the command line built from a launch configuration, the JSON lines (kinds it does
// not know, a malformed line), the Problems entries, the summary for each exit code, and the
// command against a stand-in for `vscode` with a fake lfc (diagnostics, the quick fix and the
// debug session it starts, cancellation, a crash). The contract test at the end runs the real
// `lfc explore` ($LFC_BIN or PATH) on test/fixtures/explore, which has a known hang and dead logic.
import { realLfc, skipWithoutLfc } from "./realLfc";
import assert from "node:assert/strict";
import { chmodSync, cpSync, existsSync, mkdirSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from "node:fs";
import { tmpdir } from "node:os";
import { dirname, join } from "node:path";
import { after, beforeEach, describe, it } from "node:test";
import { Uri, document, install, reset, state, type CodeAction, type Diagnostic, type DiagnosticCollection, type Recorded } from "./fakeVscode";
import { DebugClient } from "@vscode/debugadapter-testsupport";
import type { DebugProtocol } from "@vscode/debugprotocol";
import { adapterProcess } from "../src/launch";
import { extensionRoot } from "./textmate";

install();
// eslint-disable-next-line @typescript-eslint/no-require-imports
const explore = require("../src/explore") as typeof import("../src/explore");

const temporary: string[] = [];
function temp(prefix: string): string {
  const directory = mkdtempSync(join(tmpdir(), prefix));
  temporary.push(directory);
  return directory;
}
after(() => temporary.forEach((directory) => rmSync(directory, { recursive: true, force: true })));

const settings = { libraryPath: [], pushTarget: "", pushToken: "" };
const launch = { type: "lf", request: "launch", name: "Run grip" };

/** The output of `lfc explore` for the fixture, shortened: one hang, one dead port, the end. */
const HANG =
  '{"kind":"violation","violation":"hang","message":"no root port within 60 s; waiting: grip.close","state":"grip.close","file":"sources/grip.lf","line":6,"column":7,"runs":1,' +
  '"choices":[{"point":"call","service":"gripper","operation":"grasp","call":1,"state":"grip.close","step":0,"chosen":{"status":"error","value":"explore: gripper.grasp failed","delay":0.5},"world":{"status":"success","value":{"width":0.021},"delay":0.5}}],' +
  '"trace":[],"waiting":[{"state":"grip.close","ports":["done"],"operations":["gripper.grasp: replied error"]}]';
const DEAD = '{"kind":"dead","state":"grip.close","port":"dropped","file":"sources/grip.lf","line":8,"column":5}';
const END = '{"kind":"end","machine":"grip","runs":2,"states":5,"steps":90,"violations":1,"dead":1,"complete":true,"incomplete":null}';

describe("lfc explore: the command line", () => {
  it("passes the launch configuration's program, machine, world, parameter, library path and hang bound", () => {
    const run = explore.exploreRun(
      "/ws/cell/sources/grip.lf",
      {
        ...launch,
        program: "/ws/cell/sources/grip.lf",
        machine: "grip",
        world: "${workspaceFolder}/cell/world.toml",
        parameter: { speed: 0.5 },
        libPath: ["libs", "${fileDirname}/../lib"],
        maxTime: 20,
      },
      "/ws",
      "/storage/explore/grip",
    );
    assert.equal(run.cwd, "/ws");
    assert.equal(run.program, "/ws/cell/sources/grip.lf");
    assert.deepEqual(run.args, [
      "explore", "/ws/cell/sources/grip.lf", "--format", "json", "--write-tests", "/storage/explore/grip",
      "--machine", "grip",
      "--world", "/ws/cell/world.toml",
      "--param", '{"speed":0.5}',
      "--lib-path", "libs", "--lib-path", "/ws/cell/sources/../lib",
      "--max-time", "20",
    ]);
  });

  it("reads a parameter file with @, starts relative paths in `cwd`, and leaves out what is not set", () => {
    const run = explore.exploreRun("/ws/a.lf", { ...launch, program: "/ws/a.lf", parameter: "p.json", cwd: "cell" }, "/ws", "/t");
    assert.equal(run.cwd, "/ws/cell");
    assert.deepEqual(run.args, ["explore", "/ws/a.lf", "--format", "json", "--write-tests", "/t", "--param", "@p.json"]);
    assert.deepEqual(explore.exploreRun("/tmp/b.lf", { ...launch, parameter: {} }, undefined, "/t").args, ["explore", "/tmp/b.lf", "--format", "json", "--write-tests", "/t"]);
    assert.equal(explore.exploreRun("/tmp/b.lf", launch, undefined, "/t").cwd, "/tmp");
  });
});

describe("lfc explore: its JSON lines", () => {
  it("reads violations, dead logic and the end, and kinds it does not know", () => {
    const property = '{"kind":"violation","violation":"property","message":"never `x > 1` broken","state":"m","test_file":"/t/explore-m-2-property.toml","choices":[{"point":"stub","state":"m.lib","chosen":{"port":"Error","after":0}}]}';
    const output = explore.parseExploreOutput([HANG + "}", property, '{"kind":"progress","runs":3}', DEAD, '{"kind":"dead","state":"grip.release","port":null}', END, ""].join("\n"));
    assert.equal(output.malformed, undefined);
    assert.deepEqual(
      output.violations.map((v) => [v.kind, v.state, v.file, v.line, v.column, v.choices, v.testFile]),
      [
        ["hang", "grip.close", "sources/grip.lf", 6, 7, ["gripper.grasp call 1: error after 0.5 s"], undefined],
        ["property", "m", undefined, undefined, undefined, ["m.lib ends through Error after 0 s"], "/t/explore-m-2-property.toml"],
      ],
    );
    assert.deepEqual(output.dead, [
      { state: "grip.close", port: "dropped", file: "sources/grip.lf", line: 8, column: 5 },
      { state: "grip.release", port: undefined, file: undefined, line: undefined, column: undefined },
    ]);
    assert.deepEqual(output.end, { machine: "grip", runs: 2, states: 5, violations: 1, dead: 1, complete: true, incomplete: undefined });
  });

  it("names the first line that is not a JSON object", () => {
    for (const bad of ["thread 'main' panicked at src/x.rs:1:1", "[1,2]", '{"kind":"violation"']) {
      const output = explore.parseExploreOutput([HANG + "}", bad, END].join("\n"));
      assert.deepEqual(output.malformed, { line: 2, text: bad });
    }
  });

  it("turns them into Problems entries: 0-based, files from cwd, no position on the program's first line", () => {
    const output = explore.parseExploreOutput([HANG + ',"test_file":"/t/explore-grip-1-hang.toml"}', DEAD, '{"kind":"violation","violation":"error","message":"boom","state":"grip","choices":[]}', END].join("\n"));
    assert.deepEqual(explore.findings(output, "/ws/cell", "/ws/cell/sources/grip.lf"), [
      {
        file: "/ws/cell/sources/grip.lf", line: 5, character: 6, severity: "error", code: "hang",
        message: "hang in `grip.close`: no root port within 60 s; waiting: grip.close (after gripper.grasp call 1: error after 0.5 s)",
        testFile: "/t/explore-grip-1-hang.toml",
      },
      { file: "/ws/cell/sources/grip.lf", line: 0, character: 0, severity: "error", code: "error", message: "error in `grip`: boom (in the world as written)", testFile: undefined },
      { file: "/ws/cell/sources/grip.lf", line: 7, character: 4, severity: "warning", code: "dead", message: "dead logic: port `dropped` of `grip.close` is never taken in any explored run" },
    ]);
    const stopped = explore.parseExploreOutput([DEAD, END.replace('"complete":true,"incomplete":null', '"complete":false,"incomplete":"the wall-clock budget"')].join("\n"));
    assert.match(explore.findings(stopped, "/ws", "/ws/a.lf")[0].message, /in the runs explored before the search stopped$/);
  });

  it("sums up each exit code", () => {
    const clean = explore.parseExploreOutput(END.replace('"violations":1,"dead":1', '"violations":0,"dead":0'));
    const ok = { code: 0, signal: null, stderr: "" };
    assert.deepEqual(explore.summarize("grip.lf", clean, ok), { level: "information", message: "lfc explore grip: no violations (2 runs, 5 states)." });
    const found = explore.parseExploreOutput([HANG + "}", DEAD, END].join("\n"));
    assert.deepEqual(explore.summarize("grip.lf", found, { ...ok, code: 1 }), {
      level: "error",
      message: "lfc explore grip: 1 violation (2 runs, 5 states, 1 dead).",
    });
    const budget = explore.parseExploreOutput(END.replace('"violations":1,"dead":1,"complete":true,"incomplete":null', '"violations":0,"dead":0,"complete":false,"incomplete":"the wall-clock budget (60 s)"'));
    assert.deepEqual(explore.summarize("grip.lf", budget, { ...ok, code: 3 }), {
      level: "warning",
      message: "lfc explore grip: no violations so far, but the budget ran out (the wall-clock budget (60 s)) after 2 runs, 5 states.",
    });
    const none = explore.parseExploreOutput("");
    assert.deepEqual(explore.summarize("grip.lf", none, { code: 2, signal: null, stderr: "\nerror: cannot read `w.toml`: No such file\n" }), {
      level: "error",
      message: "lfc explore grip.lf failed (exit 2): error: cannot read `w.toml`: No such file (see the lfc output).",
    });
    assert.match(explore.summarize("grip.lf", none, { code: 1, signal: null, stderr: "grip.lf:3:5: error[LF0101] …" }).message, /the checks refuse the search: grip\.lf:3:5/);
    assert.match(explore.summarize("grip.lf", none, { code: null, signal: "SIGSEGV", stderr: "" }).message, /was killed by SIGSEGV/);
    assert.match(explore.summarize("grip.lf", explore.parseExploreOutput("oops"), ok).message, /line 1 of its output is not a JSON object: oops/);
  });

  it("finds the test's name in a written test file", () => {
    assert.equal(explore.testNameOf('# x\nworld = "w.toml"\n\n[[test]]\nname = "explore 1: hang in \\"grip\\""\nmachine = "grip"\n'), 'explore 1: hang in "grip"');
    assert.equal(explore.testNameOf('name = "not a test"\n'), undefined);
  });
});

/** A stand-in lfc: records its arguments, writes a counterexample into --write-tests, prints $FAKE_OUTPUT. */
function fakeLfc(directory: string): string {
  const binary = join(directory, "lfc");
  writeFileSync(
    binary,
    [
      "#!/bin/sh",
      'dir=""; previous=""',
      'for argument in "$@"; do [ "$previous" = "--write-tests" ] && dir="$argument"; previous="$argument"; done',
      'printf "%s\\n" "$@" > "$FAKE_ARGS"',
      '[ -n "$FAKE_SLEEP" ] && exec sleep "$FAKE_SLEEP"',
      'printf "[[test]]\\nname = \\"explore 1: hang in grip.close\\"\\nmachine = \\"grip\\"\\n" > "$dir/explore-grip-1-hang.toml"',
      'sed "s|@DIR@|$dir|g" "$FAKE_OUTPUT"',
      'printf "%s" "$FAKE_STDERR" >&2',
      'exit "${FAKE_EXIT:-0}"',
      "",
    ].join("\n"),
  );
  chmodSync(binary, 0o755);
  return binary;
}

describe("lfc explore: the command in VS Code", { skip: process.platform === "win32" }, () => {
  let recorded: Recorded;
  let logged: string[];
  let directory: string;
  let env: Record<string, string>;
  let workspace: string;
  let file: string;

  function start(output: string, exit: number, extra: Record<string, string> = {}) {
    writeFileSync(join(directory, "output"), output);
    Object.assign(env, { FAKE_OUTPUT: join(directory, "output"), FAKE_EXIT: String(exit), ...extra });
    return recorded.commands.get("lfc.exploreStateMachine")?.(Uri.file(file)) as Promise<import("../src/explore").Summary | undefined>;
  }

  function collection(): DiagnosticCollection {
    return recorded.diagnosticCollections[0];
  }

  beforeEach(() => {
    recorded = reset();
    logged = [];
    directory = temp("lfc-explore-");
    workspace = join(directory, "ws");
    file = join(workspace, "sources", "grip.lf");
    mkdirSync(dirname(file), { recursive: true });
    const text = "-- grips\n-- and forgets errors\ngrip {\n  port Success true\n\n  --> close {\n    port done true\n    port dropped false\n  }\n}\n";
    writeFileSync(file, text);
    env = { PATH: process.env.PATH ?? "", FAKE_ARGS: join(directory, "args") };
    state.workspaceFolders = [{ uri: Uri.file(workspace), name: "ws" }];
    state.launchConfigurations = [{ type: "lf", request: "launch", name: "grip in the cell", program: "${workspaceFolder}/sources/grip.lf", world: "world.toml" }];
    document(file, text);
    const binary = fakeLfc(directory);
    explore.registerExplore({
      lfcPath: () => binary,
      settings: () => settings,
      env,
      storageDirectory: () => join(directory, "storage"),
      log: (line) => logged.push(line),
      showOutput: () => logged.push("<shown>"),
    });
  });

  it("registers the command, the quick fix's command, the code actions and the lfc explore collection", () => {
    assert.deepEqual([...recorded.commands.keys()].sort(), ["lfc.debugCounterexample", "lfc.exploreStateMachine"]);
    assert.deepEqual(recorded.codeActionProviders.map((entry) => [entry.selector, entry.metadata]), [
      [{ language: "lf", scheme: "file" }, { providedCodeActionKinds: ["quickfix"] }],
    ]);
    assert.deepEqual(recorded.diagnosticCollections.map((c) => c.name), ["lfc explore"]);
  });

  it("explores with the Run command's world, puts findings in Problems and debugs a counterexample", async () => {
    state.answer = "Show Problems";
    const summary = await start([HANG + ',"test_file":"@DIR@/explore-grip-1-hang.toml"}', DEAD, END].join("\n"), 1, { FAKE_STDERR: "a warning from lfc\n" });
    assert.deepEqual(summary, { level: "error", message: "lfc explore grip: 1 violation (2 runs, 5 states, 1 dead)." });
    const args = readFileSync(join(directory, "args"), "utf8").trim().split("\n");
    const tests = args[args.indexOf("--write-tests") + 1];
    assert.ok(tests.startsWith(join(directory, "storage", "explore", "grip-")), tests);
    assert.deepEqual(args, ["explore", file, "--format", "json", "--write-tests", tests, "--world", "world.toml"]);
    assert.deepEqual(recorded.progress.map((p) => [p.options.title, p.options.cancellable]), [["lfc explore grip.lf", true]]);
    assert.deepEqual(recorded.errors, [summary?.message]);
    assert.deepEqual(recorded.buttons, [{ message: summary?.message, buttons: ["Show Problems"] }]);
    await new Promise((resolve) => setImmediate(resolve));
    assert.deepEqual(recorded.executed, [["workbench.actions.view.problems"]]);
    assert.ok(logged.includes("a warning from lfc"), logged.join("\n"));

    const diagnostics = collection().entries.get(file) as Diagnostic[];
    assert.deepEqual(
      diagnostics.map((d) => [d.severity, d.source, d.code, d.range.start.line, d.range.start.character, d.range.end.character, d.message.slice(0, 24)]),
      [
        [0, "lfc explore", "hang", 5, 6, 6 + "close".length, "hang in `grip.close`: no"],
        [1, "lfc explore", "dead", 7, 4, 4 + "port".length, "dead logic: port `droppe"],
      ],
    );

    const provider = recorded.codeActionProviders[0].provider;
    const actions = provider.provideCodeActions(document(file, ""), diagnostics[0].range, { diagnostics }) as CodeAction[];
    assert.deepEqual(actions.map((a) => [a.title, a.kind, a.command?.command, a.isPreferred]), [
      ["Debug this counterexample", "quickfix", "lfc.debugCounterexample", true],
      ["Open the counterexample test", "quickfix", "vscode.open", undefined],
    ]);
    const test = join(tests, "explore-grip-1-hang.toml");
    assert.equal((actions[1].command?.arguments?.[0] as Uri).fsPath, test);
    await recorded.commands.get("lfc.debugCounterexample")?.(...(actions[0].command?.arguments ?? []));
    assert.equal(recorded.started.length, 1);
    assert.deepEqual(recorded.started[0].config, {
      type: "lf",
      request: "launch",
      name: "Debug explore 1: hang in grip.close",
      program: file,
      test,
      testName: "explore 1: hang in grip.close",
      cwd: workspace,
    });
    assert.equal((recorded.started[0].folder as { name: string }).name, "ws");

    // Dead logic has no counterexample; diagnostics of others get no action.
    assert.deepEqual(provider.provideCodeActions(document(file, ""), diagnostics[1].range, { diagnostics: [diagnostics[1]] }), []);
    const foreign = { ...diagnostics[0], source: "lfc" };
    assert.deepEqual(provider.provideCodeActions(document(file, ""), diagnostics[0].range, { diagnostics: [foreign] }), []);
  });

  it("replaces a file's findings on the next search, and says when it is clean", async () => {
    await start([HANG + "}", END].join("\n"), 1);
    assert.equal(collection().entries.get(file)?.length, 1);
    const summary = await start(END.replace('"violations":1,"dead":1', '"violations":0,"dead":0'), 0);
    assert.equal(summary?.level, "information");
    assert.equal(collection().entries.get(file), undefined);
    assert.deepEqual(recorded.infos, ["lfc explore grip: no violations (2 runs, 5 states)."]);
    assert.deepEqual(recorded.buttons.map((b) => b.buttons), [["Show Problems"], []], "nothing to show for a clean search");
  });

  it("kills lfc when the notification is cancelled", async () => {
    const running = start("", 0, { FAKE_SLEEP: "30" });
    const began = Date.now();
    while (!existsSync(join(directory, "args")) && Date.now() - began < 10_000) await new Promise((resolve) => setTimeout(resolve, 20));
    recorded.progress[0].cancel();
    assert.deepEqual(await running, { level: "information", message: "lfc explore grip.lf: cancelled." });
    assert.ok(Date.now() - began < 10_000, "lfc was killed, not waited for");
    assert.equal(collection().entries.size, 0);
  });

  it("supersedes a search of the same file that is still running", async () => {
    const first = start("", 0, { FAKE_SLEEP: "30" });
    const began = Date.now();
    while (!existsSync(join(directory, "args")) && Date.now() - began < 10_000) await new Promise((resolve) => setTimeout(resolve, 20));
    delete env.FAKE_SLEEP;
    const second = start([HANG + "}", END].join("\n"), 1);
    assert.deepEqual(await first, { level: "information", message: "lfc explore grip.lf: cancelled." });
    assert.equal((await second)?.level, "error");
    assert.equal(collection().entries.get(file)?.length, 1);
  });

  it("says what broke when lfc's output is not JSON lines or lfc fails, with stderr in the output", async () => {
    state.answer = "Show Output";
    const crashed = await start([HANG + "}", "thread 'main' panicked at 'boom'"].join("\n"), 101, { FAKE_STDERR: "note: run with RUST_BACKTRACE=1\n" });
    assert.equal(crashed?.level, "error");
    assert.match(crashed?.message ?? "", /grip\.lf: line 2 of its output is not a JSON object: thread 'main' panicked at 'boom'/);
    assert.ok(logged.includes("note: run with RUST_BACKTRACE=1"), logged.join("\n"));
    const failed = await start("", 2, { FAKE_STDERR: "error: cannot read the world `cell/world.toml`\n" });
    assert.match(failed?.message ?? "", /failed \(exit 2\): error: cannot read the world `cell\/world\.toml`/);
    assert.deepEqual(recorded.errors, [crashed?.message, failed?.message]);
    assert.deepEqual(recorded.buttons.map((b) => b.buttons), [["Show Output"], ["Show Output"]]);
    assert.equal(collection().entries.size, 0, "nothing is published from a broken search");
    await new Promise((resolve) => setImmediate(resolve));
    assert.equal(logged.filter((line) => line === "<shown>").length, 2, "Show Output shows the lfc output");
  });
});

const lfc = realLfc;
const skip = skipWithoutLfc("explore");

describe("contract: the real lfc explore", { skip }, () => {
  it("finds the fixture's hang and dead logic at their positions and writes the counterexample the quick fix debugs", async () => {
    const recorded = reset();
    const cell = join(extensionRoot, "test", "fixtures", "explore");
    const grip = join(cell, "sources", "grip.lf");
    state.workspaceFolders = [{ uri: Uri.file(cell), name: "cell" }];
    state.launchConfigurations = [{ type: "lf", request: "launch", name: "grip", program: "${workspaceFolder}/sources/grip.lf", world: "world.toml", maxTime: 5 }];
    const text = readFileSync(grip, "utf8");
    document(grip, text);
    const storage = temp("lfc-explore-contract-");
    explore.registerExplore({ lfcPath: () => lfc, settings: () => settings, env: process.env, storageDirectory: () => storage, log: () => {}, showOutput: () => {} });
    const summary = await (recorded.commands.get("lfc.exploreStateMachine")?.(Uri.file(grip)) as Promise<import("../src/explore").Summary>);
    assert.equal(summary.level, "error", summary.message);
    assert.match(summary.message, /^lfc explore grip: 1 violation \(\d+ runs, \d+ states, 2 dead\)\.$/);

    const lines = text.split("\n");
    const diagnostics = recorded.diagnosticCollections[0].entries.get(grip) as Diagnostic[];
    const shown = JSON.stringify(diagnostics.map((d) => [d.range, d.message]));
    const word = (d: Diagnostic) => lines[d.range.start.line].slice(d.range.start.character, d.range.end.character);
    assert.deepEqual(diagnostics.map((d) => [d.severity, d.code]), [[0, "hang"], [1, "dead"], [1, "dead"]], shown);
    // lfc puts the hang on the condition of the port it waits for, and dead logic where it is written.
    assert.match(lines[diagnostics[0].range.start.line], /port done service/, shown);
    assert.equal(word(diagnostics[0]), "service", shown);
    assert.match(lines[diagnostics[1].range.start.line], /port dropped/, shown);
    assert.ok(diagnostics[2].range.start.line >= lines.indexOf("  release {"), shown);
    assert.notEqual(word(diagnostics[2]), "", shown);
    assert.match(diagnostics[0].message, /^hang in `grip.close`: .*\(after gripper\.grasp call 1: error/);
    assert.match(diagnostics[1].message, /port `dropped` of `grip.close` is never taken in any explored run/);

    const actions = recorded.codeActionProviders[0].provider.provideCodeActions(document(grip, text), diagnostics[0].range, { diagnostics }) as CodeAction[];
    assert.equal(actions.length, 2, "the hang has its quick fixes (lfc named the written test in `test_file`)");
    const config = actions[0].command?.arguments?.[0] as Record<string, string>;
    assert.equal(config.program, grip);
    assert.equal(config.testName, "explore 1: hang in grip.close");
    assert.match(config.test, /explore-grip-1-hang\.toml$/);
    const written = readFileSync(config.test, "utf8");
    assert.match(written, /^machine = "grip"$/m);
    assert.match(written, /^\[test\.operations\.gripper\.grasp\]$/m);
  });

  it("reports a machine that does not check as a refused search, with lfc's diagnostic", async () => {
    const recorded = reset();
    const cell = temp("lfc-explore-broken-");
    cpSync(join(extensionRoot, "test", "fixtures", "explore"), cell, { recursive: true });
    const grip = join(cell, "sources", "grip.lf");
    const text = readFileSync(grip, "utf8").replace("grip {\n", "grip {\n  port Error\n");
    writeFileSync(grip, text);
    document(grip, text);
    state.workspaceFolders = [{ uri: Uri.file(cell), name: "cell" }];
    const logged: string[] = [];
    explore.registerExplore({ lfcPath: () => lfc, settings: () => settings, env: process.env, storageDirectory: () => temp("lfc-explore-storage-"), log: (line) => logged.push(line), showOutput: () => {} });
    const summary = await (recorded.commands.get("lfc.exploreStateMachine")?.(Uri.file(grip)) as Promise<import("../src/explore").Summary>);
    assert.equal(summary.level, "error");
    assert.match(summary.message, /^lfc explore grip\.lf: the checks refuse the search: .*grip\.lf:\d+:\d+: error\[LF0015\]/);
    assert.ok(logged.some((line) => line.includes("LF0015")), "lfc's diagnostics are in the output");
    assert.equal(recorded.diagnosticCollections[0].entries.size, 0);
  });
});

// The quick fix's session in the real `lfc dap`: it replays the counterexample (the grasp fails,
// nothing fires), through the `test`/`testName` launch attributes.
const dapSkip = skip || skipWithoutLfc("dap");

describe("contract: Debug this counterexample in the real lfc dap", { skip: dapSkip }, () => {
  it("replays the hang: the grasp's error reply, then no root port", async () => {
    const recorded = reset();
    const cell = join(extensionRoot, "test", "fixtures", "explore");
    const grip = join(cell, "sources", "grip.lf");
    state.workspaceFolders = [{ uri: Uri.file(cell), name: "cell" }];
    state.launchConfigurations = [{ type: "lf", request: "launch", name: "grip", program: "${workspaceFolder}/sources/grip.lf", world: "world.toml", maxTime: 5 }];
    const text = readFileSync(grip, "utf8");
    document(grip, text);
    explore.registerExplore({ lfcPath: () => lfc, settings: () => settings, env: process.env, storageDirectory: () => temp("lfc-explore-dap-"), log: () => {}, showOutput: () => {} });
    await recorded.commands.get("lfc.exploreStateMachine")?.(Uri.file(grip));
    const diagnostics = recorded.diagnosticCollections[0].entries.get(grip) as Diagnostic[];
    const actions = recorded.codeActionProviders[0].provider.provideCodeActions(document(grip, text), diagnostics[0].range, { diagnostics }) as CodeAction[];
    const config = actions[0].command?.arguments?.[0] as DebugProtocol.LaunchRequestArguments;

    const adapter = adapterProcess(lfc as string, settings, cell, process.env);
    const client = new DebugClient(adapter.command, adapter.args[0], "lf", { cwd: adapter.options.cwd, env: adapter.options.env }, true);
    client.defaultTimeout = 30000;
    await client.start();
    try {
      const output: string[] = [];
      client.on("output", (event: DebugProtocol.OutputEvent) => output.push(event.body.output));
      const terminated = client.waitForEvent("terminated");
      await client.initializeRequest({ adapterID: "lf", linesStartAt1: true, columnsStartAt1: true, pathFormat: "path" });
      await client.launchRequest(config);
      await client.configurationDoneRequest();
      await terminated;
      const shown = output.join("");
      assert.match(shown, /gripper\.grasp: error "explore: gripper\.grasp failed"/, shown);
      assert.match(shown, /no root port/, shown);
    } finally {
      await client.stop();
    }
  });
});
