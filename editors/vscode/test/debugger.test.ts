// debugger.ts against a stand-in for `vscode`: the descriptor factory, the configuration
// provider for F5 without launch.json, the code lens on the root state and the commands it runs.
import assert from "node:assert/strict";
import { join } from "node:path";
import { beforeEach, describe, it } from "node:test";
import { Position, Uri, document, install, reset, state, type CodeLens, type DebugAdapterExecutable, type EvaluatableExpression, type Recorded } from "./fakeVscode";
import { repoRoot } from "./textmate";

install();
// eslint-disable-next-line @typescript-eslint/no-require-imports
const debuggerModule = require("../src/debugger") as typeof import("../src/debugger");

const pickAndPlace = join(repoRoot, "examples", "pick_and_place", "sources", "pick_and_place.lf");
const settings = { libraryPath: ["libs"], pushTarget: "", pushToken: "" };

describe("the debugger in VS Code", () => {
  let recorded: Recorded;
  let binary: string | undefined;
  let logged: string[];

  beforeEach(() => {
    recorded = reset();
    binary = "/opt/lfc/bin/lfc";
    logged = [];
    state.workspaceFolders = [{ uri: Uri.file("/ws"), name: "ws" }];
    debuggerModule.registerDebugger({
      lfcPath: () => binary,
      settings: () => settings,
      firstWorkspaceFolder: () => "/first",
      env: { PATH: "/usr/bin" },
      log: (line) => logged.push(line),
    });
  });

  it("registers the factory, the configuration provider, the lens and both commands", () => {
    assert.deepEqual([...recorded.factories.keys()], ["lf"]);
    assert.deepEqual([...recorded.providers.keys()], ["lf"]);
    assert.deepEqual(recorded.codeLensProviders.map((entry) => entry.selector), [{ language: "lf", scheme: "file" }]);
    assert.deepEqual(recorded.expressionProviders.map((entry) => entry.selector), [{ language: "lf" }]);
    assert.deepEqual([...recorded.commands.keys()].sort(), ["lfc.debugStateMachine", "lfc.runStateMachine"]);
  });

  it("starts `lfc dap` in the session's folder, else the first one", () => {
    const factory = recorded.factories.get("lf");
    const adapter = factory?.createDebugAdapterDescriptor({ name: "Debug app", workspaceFolder: { uri: Uri.file("/ws") } }) as DebugAdapterExecutable;
    assert.equal(adapter.command, "/opt/lfc/bin/lfc");
    assert.deepEqual(adapter.args, ["dap"]);
    assert.equal(adapter.options.cwd, "/ws");
    assert.equal(adapter.options.env?.LFC_LIB_PATH, "/ws/libs");
    assert.equal(adapter.options.env?.PATH, "/usr/bin");
    assert.deepEqual(logged, ['Starting /opt/lfc/bin/lfc dap for "Debug app".']);
    const unfoldered = factory?.createDebugAdapterDescriptor({ name: "x" }) as DebugAdapterExecutable;
    assert.equal(unfoldered.options.cwd, "/first");
  });

  it("fails the session when lfc is missing", () => {
    binary = undefined;
    assert.throws(() => recorded.factories.get("lf")?.createDebugAdapterDescriptor({ name: "x" }), /lfc was not found.*lfc\.path/);
  });

  it("resolves F5 without launch.json to the active file, or refuses with a reason", () => {
    const provider = recorded.providers.get("lf");
    state.activeEditor = { document: document("/ws/app.lf", "app {}") };
    assert.deepEqual(provider?.resolveDebugConfiguration(undefined, {}), {
      type: "lf",
      request: "launch",
      name: "Debug app",
      program: "/ws/app.lf",
    });
    state.activeEditor = { document: document("/ws/notes.md", "# notes", "markdown") };
    assert.equal(provider?.resolveDebugConfiguration(undefined, {}), undefined);
    assert.match(recorded.errors[0], /Nothing to debug/);
  });

  it("puts Run, Debug and Explore on the root state's name", () => {
    const text = "-- comment\n\npick_and_place {\n  port Success true\n}\n";
    const lenses = recorded.codeLensProviders[0].provider.provideCodeLenses(document("/ws/p.lf", text)) as CodeLens[];
    assert.deepEqual(
      lenses.map((lens) => [lens.command.title, lens.command.command, lens.range.start.line, lens.range.start.character, lens.range.end.character]),
      [
        ["Run state machine", "lfc.runStateMachine", 2, 0, "pick_and_place".length],
        ["Debug state machine", "lfc.debugStateMachine", 2, 0, "pick_and_place".length],
        ["Explore", "lfc.exploreStateMachine", 2, 0, "pick_and_place".length],
      ],
    );
    assert.equal((lenses[0].command.arguments?.[0] as Uri).fsPath, "/ws/p.lf");
    assert.deepEqual(recorded.codeLensProviders[0].provider.provideCodeLenses(document("/ws/q.lf", "-- nothing yet\n")), []);
  });

  it("hovers evaluate the access path under the mouse", () => {
    const text = 'grip {\n  port success child("close").result.width > 0\n}';
    const provider = recorded.expressionProviders[0].provider;
    const column = text.split("\n")[1].indexOf("width") + 2;
    const found = provider.provideEvaluatableExpression(document("/ws/g.lf", text), new Position(1, column)) as EvaluatableExpression;
    assert.equal(found.expression, 'child("close").result.width');
    assert.deepEqual([found.range.start.line, found.range.start.character], [1, text.split("\n")[1].indexOf("child")]);
    assert.equal(provider.provideEvaluatableExpression(document("/ws/g.lf", text), new Position(1, 1)), undefined);
  });

  it("debugs a file from its lens with its launch.json configuration", async () => {
    state.workspaceFolders = [{ uri: Uri.file(join(repoRoot, "examples")), name: "examples" }];
    state.launchConfigurations = [
      { type: "lf", request: "launch", name: "pick in the test cell", program: "${workspaceFolder}/pick_and_place/sources/pick_and_place.lf", world: "pick_and_place/tests/world.toml" },
    ];
    const { readFileSync } = await import("node:fs");
    document(pickAndPlace, readFileSync(pickAndPlace, "utf8"));
    const started = await recorded.commands.get("lfc.debugStateMachine")?.(Uri.file(pickAndPlace));
    assert.equal(started, true);
    assert.equal(recorded.started.length, 1);
    const { folder, config, options } = recorded.started[0];
    assert.equal((folder as { name: string }).name, "examples");
    assert.deepEqual(config, { type: "lf", request: "launch", name: "pick in the test cell", program: pickAndPlace, world: "pick_and_place/tests/world.toml" });
    assert.deepEqual(options, { noDebug: false });
  });

  it("runs the active file without debugging when it has no configuration", async () => {
    state.activeEditor = { document: document("/ws/app.lf", "app {\n}\n") };
    await recorded.commands.get("lfc.runStateMachine")?.();
    assert.deepEqual(recorded.started[0].config, { type: "lf", request: "launch", name: "Run app", program: "/ws/app.lf", noDebug: true });
    assert.deepEqual(recorded.started[0].options, { noDebug: true });
  });

  it("says why it cannot start: no .lf file, no root state", async () => {
    state.activeEditor = { document: document("/ws/notes.md", "# notes", "markdown") };
    assert.equal(await recorded.commands.get("lfc.debugStateMachine")?.(), false);
    document("/ws/empty.lf", "-- todo\n");
    assert.equal(await recorded.commands.get("lfc.runStateMachine")?.(Uri.file("/ws/empty.lf")), false);
    assert.deepEqual(recorded.errors, ["lfc: Debug state machine needs an open .lf file.", "/ws/empty.lf has no root state to run (see the Problems panel)."]);
    assert.equal(recorded.started.length, 0);
  });
});
