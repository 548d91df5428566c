// The real `lfc dap`, started as the extension's descriptor factory starts it (launch.ts's
// adapterProcess) with the configuration the code lens picks from launch.json (launchForFile),
// driven by Microsoft's DebugClient (@vscode/debugadapter-testsupport) through
// the sequence VS Code uses: a breakpoint inside a Lua script of examples/ (motion_lib's grip,
// reached from pick_and_place), the stack, a table local opened, the REPL (a Lua local, an LF
// expression), step over, step back to the same stop, continue to the end and its exit code.
// Needs an lfc with `dap` ($LFC_BIN or PATH); skipped, saying so, without one.
import { realLfc, skipWithoutLfc } from "./realLfc";
import assert from "node:assert/strict";
import { join } from "node:path";
import { afterEach, beforeEach, describe, it } from "node:test";
import { DebugClient } from "@vscode/debugadapter-testsupport";
import type { DebugProtocol } from "@vscode/debugprotocol";
import { adapterProcess, launchForFile } from "../src/launch";
import { repoRoot } from "./textmate";

const lfc = realLfc;
const skip = skipWithoutLfc("dap");

const examples = join(repoRoot, "examples");
const program = join(examples, "pick_and_place", "sources", "pick_and_place.lf");
const world = join(examples, "pick_and_place", "tests", "world.toml");
const grip = join(examples, "motion_lib", "sources", "grip.lf");
/** grip.lf: `setResult({ grasped = true, width = grasp.result.width })`, in close's action. */
const SET_RESULT_LINE = 36;

type Variable = DebugProtocol.Variable;

/** A scope's (or a structured value's) variables. */
async function variables(client: DebugClient, reference: number): Promise<Variable[]> {
  return (await client.variablesRequest({ variablesReference: reference })).body.variables;
}

/** Follows `path` (names) down from a variable reference. */
async function lookUp(client: DebugClient, reference: number, path: string[]): Promise<Variable | undefined> {
  let found: Variable | undefined;
  for (const name of path) {
    if (reference === 0) return undefined;
    found = (await variables(client, reference)).find((variable) => variable.name === name);
    if (found === undefined) return undefined;
    reference = found.variablesReference;
  }
  return found;
}

interface Stop {
  threadId: number;
  frames: DebugProtocol.StackFrame[];
}

async function stopped(client: DebugClient, reason: string): Promise<Stop> {
  const event = (await client.waitForEvent("stopped")) as DebugProtocol.StoppedEvent;
  assert.equal(event.body.reason, reason);
  const threadId = event.body.threadId ?? (await client.threadsRequest()).body.threads[0].id;
  const frames = (await client.stackTraceRequest({ threadId })).body.stackFrames;
  return { threadId, frames };
}

/** What the test compares between the first hit and the replayed one. */
async function snapshot(client: DebugClient, stop: Stop) {
  const [lua, close] = stop.frames;
  const luaScopes = (await client.scopesRequest({ frameId: lua.id })).body.scopes;
  const locals = luaScopes.find((scope) => scope.name === "Locals");
  assert.ok(locals !== undefined, `a Locals scope in the Lua frame: ${JSON.stringify(luaScopes.map((scope) => scope.name))}`);
  const grasp = await lookUp(client, locals.variablesReference, ["grasp"]);
  const stateScopes = (await client.scopesRequest({ frameId: close.id })).body.scopes;
  const values: Record<string, string | undefined> = {};
  for (const scope of stateScopes) {
    for (const path of [["parameter", "width"], ["parameter", "force"]]) {
      const found = await lookUp(client, scope.variablesReference, path);
      if (found !== undefined) values[path.join(".")] = found.value;
    }
  }
  const status = await client.evaluateRequest({ expression: 'service("gripper").operation("grasp").status', frameId: close.id, context: "watch" });
  return {
    frames: stop.frames.map((frame) => [frame.name, frame.source?.path, frame.line]),
    grasp: grasp?.value,
    parameter: values,
    status: status.body.result,
  };
}

describe("lfc dap through Microsoft's DebugClient", { skip }, () => {
  let client: DebugClient;

  beforeEach(async () => {
    const adapter = adapterProcess(lfc as string, { libraryPath: [], pushTarget: "", pushToken: "" }, examples, process.env);
    assert.deepEqual(adapter.args, ["dap"]);
    client = new DebugClient(adapter.command, adapter.args[0], "lf", { cwd: adapter.options.cwd, env: adapter.options.env }, true);
    client.defaultTimeout = 30000;
    await client.start();
  });

  afterEach(async () => {
    await client.stop();
  });

  it("stops in grip's Lua, opens a table, evaluates, steps over and back, and runs to the end", async () => {
    // The sequence VS Code runs: initialize, launch, breakpoints once `initialized` came,
    // configurationDone; then the run goes until the breakpoint.
    const initializedEvent = client.waitForEvent("initialized");
    const initialized = await client.initializeRequest({ adapterID: "lf", linesStartAt1: true, columnsStartAt1: true, pathFormat: "path" });
    assert.equal(initialized.body?.supportsStepBack, true, "supportsStepBack");
    assert.equal(initialized.body?.supportsConfigurationDoneRequest, true);
    // The configuration the code lens on pick_and_place.lf starts: launch.json's entry for the
    // file (its world applies), as the extension picks it.
    const launchJson = [{ type: "lf", request: "launch", name: "pick_and_place in the cell", program: "${workspaceFolder}/pick_and_place/sources/pick_and_place.lf", world }];
    const config = launchForFile(program, "pick_and_place", launchJson, examples, false);
    assert.equal(config.world, world, "launch.json's configuration for the file was chosen");
    await client.launchRequest(config as DebugProtocol.LaunchRequestArguments);
    await initializedEvent;
    const set = await client.setBreakpointsRequest({ source: { path: grip }, breakpoints: [{ line: SET_RESULT_LINE }] });
    assert.equal(set.body.breakpoints.length, 1);
    assert.equal(set.body.breakpoints[0].verified, true, "a line inside a Lua script is a verified breakpoint");
    assert.equal(set.body.breakpoints[0].line, SET_RESULT_LINE);
    const hit = stopped(client, "breakpoint");
    await client.configurationDoneRequest();
    const { threadId, frames } = await hit;

    // The innermost Lua frame, then the active states innermost first.
    assert.equal(frames[0].source?.path, grip);
    assert.equal(frames[0].line, SET_RESULT_LINE);
    const states = frames.slice(1).map((frame) => frame.name);
    assert.deepEqual(states.slice(0, 3), ["pick_and_place.pick.close", "pick_and_place.pick", "pick_and_place"], JSON.stringify(states));
    const first = await snapshot(client, { threadId, frames });
    assert.ok(first.grasp !== undefined, "the Lua local `grasp` is shown");
    // pick_and_place's where: grasp = { width = 0.02, force = 30 }, through grip to close.
    assert.deepEqual(first.parameter, { "parameter.width": "0.02", "parameter.force": "30" });
    assert.match(first.status, /success/);

    // The table local opens: the operation's status and result, by field.
    const [lua, close] = frames;
    const luaScopes = (await client.scopesRequest({ frameId: lua.id })).body.scopes;
    const locals = luaScopes.find((scope) => scope.name === "Locals")?.variablesReference ?? 0;
    const grasp = await lookUp(client, locals, ["grasp"]);
    assert.ok(grasp !== undefined && grasp.variablesReference > 0, "`grasp` is expandable");
    const fields = (await variables(client, grasp.variablesReference)).map((variable) => variable.name);
    for (const field of ["status", "result", "error"]) assert.ok(fields.includes(field), `grasp.${field} in ${JSON.stringify(fields)}`);
    const status = await lookUp(client, locals, ["grasp", "status"]);
    assert.equal(status?.value, '"success"');
    const width = await lookUp(client, locals, ["grasp", "result", "width"]);
    assert.equal(width?.type, "number");
    assert.equal(width?.evaluateName, "grasp.result.width");
    // The REPL: a Lua local of the Lua frame, an LF expression at the state's frame.
    const repl = await client.evaluateRequest({ expression: "grasp.result.width", frameId: lua.id, context: "repl" });
    assert.equal(repl.body.result, width?.value);
    const lf = await client.evaluateRequest({ expression: "parameter.width", frameId: close.id, context: "repl" });
    assert.equal(lf.body.result, "0.02");

    // Step over: to the script's next line, then (the script returns) `close`'s next position,
    // its port `held` (line 16). Lua may report the line of a jump's target (an `end`) on the
    // way: each is a stop of its own, as it is for a breakpoint.
    let overStop: Stop | undefined;
    let overs = 0;
    while (overs < 5 && (overStop === undefined || / \(Lua line \d+\)$/.test(overStop.frames[0].name))) {
      const over = stopped(client, "step"); // listening before the request: the event may follow its response at once
      await client.nextRequest({ threadId });
      overStop = await over;
      overs += 1;
    }
    assert.equal(overStop?.frames[0].name, "pick_and_place.pick.close", JSON.stringify(overStop?.frames[0]));
    assert.equal(overStop?.frames[0].line, 16);

    // Step back as many times: exactly the first stop again, the same stack and values.
    let back: Stop | undefined;
    for (let i = 0; i < overs; i += 1) {
      const stepped = stopped(client, "step");
      await client.stepBackRequest({ threadId });
      back = await stepped;
    }
    assert.ok(back !== undefined);
    assert.deepEqual(await snapshot(client, back), first);

    // Continue to the end: the run leaves through a root port, exit code 0.
    const exited = client.waitForEvent("exited");
    await client.setBreakpointsRequest({ source: { path: grip }, breakpoints: [] });
    await client.continueRequest({ threadId: back.threadId });
    assert.equal(((await exited) as DebugProtocol.ExitedEvent).body.exitCode, 0);
  });
});
