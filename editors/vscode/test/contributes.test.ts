// package.json's debugger contribution: the `lf` debug type with every launch attribute of
// `lfc dap` described, configurations that fit those attributes, breakpoints in `lf` files,
// and the run/debug commands with their menus.
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import { join } from "node:path";
import { describe, it } from "node:test";
import { DEBUG_COMMAND_IDS, DEBUG_TYPE } from "../src/launch";
import { extensionRoot, repoRoot } from "./textmate";

const manifest = JSON.parse(readFileSync(join(extensionRoot, "package.json"), "utf8"));
const contributes = manifest.contributes;

interface Attribute {
  type: string | string[];
  description: string;
  default?: unknown;
  items?: { type: string };
}

const debuggers = contributes.debuggers as {
  type: string;
  label: string;
  languages: string[];
  configurationAttributes: { launch: { properties: Record<string, Attribute>; required?: string[] } };
  initialConfigurations: Record<string, unknown>[];
  configurationSnippets: { label: string; description: string; body: Record<string, unknown> }[];
}[];

/** The launch arguments of issue 12, `machine`/`cwd`, and `test`/`testName` (issue 24): what `lfc dap` reads from `launch` (crates/lf-dap/src/launch.rs). */
const LAUNCH_ATTRIBUTES = ["program", "stateMachine", "machine", "parameter", "world", "libPath", "stopOnEntry", "maxTime", "cwd", "test", "testName"];

function typeOf(value: unknown): string {
  if (Array.isArray(value)) return "array";
  if (value === null) return "null";
  return typeof value;
}

/** Does `value` fit the attribute's JSON-schema type? A snippet's `^"…"` string is a string. */
function fits(attribute: Attribute, value: unknown): boolean {
  const types = ([] as string[]).concat(attribute.type);
  const type = typeOf(value);
  if (!types.includes(type)) return false;
  if (type === "array" && attribute.items !== undefined) return (value as unknown[]).every((item) => typeOf(item) === attribute.items?.type);
  return true;
}

describe("contributes.debuggers", () => {
  it("declares the lf debug type for lf files", () => {
    assert.equal(debuggers.length, 1);
    const [debug] = debuggers;
    assert.equal(debug.type, DEBUG_TYPE);
    assert.match(debug.label, /Lingua Franka/);
    assert.deepEqual(debug.languages, ["lf"]);
    assert.deepEqual(contributes.breakpoints, [{ language: "lf" }]);
    assert.ok(manifest.activationEvents.includes("onDebugResolve:lf"));
  });

  it("matches the launch arguments lfc dap reads (crates/lf-dap/src/launch.rs)", () => {
    const source = readFileSync(join(repoRoot, "crates", "lf-dap", "src", "launch.rs"), "utf8");
    const struct = /pub struct LaunchArgs \{([\s\S]*?)\n\}/.exec(source);
    assert.ok(struct !== null, "LaunchArgs in launch.rs");
    const fields = [...struct[1].matchAll(/pub (\w+):/g)]
      .map((match) => match[1].replace(/_(\w)/g, (_, c: string) => c.toUpperCase()))
      .filter((field) => field !== "noDebug"); // set by VS Code for Run Without Debugging
    assert.deepEqual([...fields].sort(), [...LAUNCH_ATTRIBUTES].sort());
  });

  it("describes every launch attribute, and only those", () => {
    const properties = debuggers[0].configurationAttributes.launch.properties;
    assert.deepEqual(Object.keys(properties).sort(), [...LAUNCH_ATTRIBUTES].sort());
    for (const [name, attribute] of Object.entries(properties)) {
      assert.ok(attribute.description.length > 20, `${name} has a description`);
      if (attribute.default !== undefined) assert.ok(fits(attribute, attribute.default), `${name}'s default fits its type`);
    }
    assert.deepEqual(properties.stopOnEntry.type, "boolean");
    assert.deepEqual(properties.maxTime.type, "number");
    assert.deepEqual(properties.parameter.type, ["object", "string"]);
    assert.match(properties.stateMachine.description, /Franka's extension/);
    // A configuration may name its machine either way, so neither is required.
    assert.equal(debuggers[0].configurationAttributes.launch.required, undefined);
  });

  it("has initial configurations and snippets that fit the attributes", () => {
    const properties = debuggers[0].configurationAttributes.launch.properties;
    const bodies = [...debuggers[0].initialConfigurations, ...debuggers[0].configurationSnippets.map((snippet) => snippet.body)];
    assert.ok(debuggers[0].initialConfigurations.length >= 1);
    assert.ok(debuggers[0].configurationSnippets.length >= 3);
    for (const body of bodies) {
      assert.equal(body.type, "lf");
      assert.equal(body.request, "launch");
      assert.equal(typeof body.name, "string");
      assert.ok(typeof body.program === "string" || typeof body.stateMachine === "string", `${body.name} names a machine`);
      for (const [key, value] of Object.entries(body)) {
        if (["type", "request", "name"].includes(key)) continue;
        assert.ok(key in properties, `${body.name}: ${key} is an attribute`);
        assert.ok(fits(properties[key], value), `${body.name}: ${key} fits ${JSON.stringify(properties[key].type)}`);
      }
    }
    for (const snippet of debuggers[0].configurationSnippets) {
      assert.ok(snippet.label.startsWith("Lingua Franka: "), snippet.label);
      assert.ok(snippet.description.length > 0);
      // `^"\${…}"` keeps VS Code's variables out of the snippet syntax (they are escaped).
      for (const value of Object.values(snippet.body)) {
        if (typeof value === "string" && value.includes("${workspaceFolder}")) assert.match(value, /^\^".*\\\$\{workspaceFolder\}.*"$/);
      }
    }
    assert.ok(
      debuggers[0].configurationSnippets.some((snippet) => "stateMachine" in snippet.body),
      "a snippet in the form of Franka's launch.json",
    );
  });

  it("contributes the run, debug and explore commands, on the editor's run menu", () => {
    const commands = new Map((contributes.commands as { command: string; title: string }[]).map((c) => [c.command, c.title]));
    assert.equal(commands.get(DEBUG_COMMAND_IDS.run), "Run state machine");
    assert.equal(commands.get(DEBUG_COMMAND_IDS.debug), "Debug state machine");
    assert.equal(commands.get(DEBUG_COMMAND_IDS.explore), "Explore this state machine");
    const run = (contributes.menus["editor/title/run"] as { command: string; when: string }[]).map((entry) => entry.command);
    assert.deepEqual(run, [DEBUG_COMMAND_IDS.run, DEBUG_COMMAND_IDS.debug, DEBUG_COMMAND_IDS.explore]);
    assert.deepEqual(contributes.menus["editor/context"], [{ command: DEBUG_COMMAND_IDS.explore, when: "editorLangId == lf", group: "lfc@1" }]);
    const palette = (contributes.menus.commandPalette as { command: string }[]).map((entry) => entry.command);
    assert.ok(palette.includes(DEBUG_COMMAND_IDS.explore), "explore is in the Command Palette for lf files");
    for (const entry of contributes.menus.commandPalette as { command: string; when: string }[]) {
      assert.equal(entry.when, "editorLangId == lf", entry.command);
    }
  });
});
