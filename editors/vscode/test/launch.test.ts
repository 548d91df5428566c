// launch.ts: the `lfc dap` process, configurations completed for F5 and the code lens, and the
// root state the lens sits on (also over every corpus source and example).
import { corpusSkip, referencePlatform } from "./corpus";
import assert from "node:assert/strict";
import { readFileSync, readdirSync, statSync } from "node:fs";
import { join } from "node:path";
import { describe, it } from "node:test";
import { adapterProcess, fileLaunch, launchForFile, resolveLaunch, rootState } from "../src/launch";
import { repoRoot } from "./textmate";

const settings = { libraryPath: ["libs"], pushTarget: "", pushToken: "" };

function lfFiles(directory: string): string[] {
  return readdirSync(directory).flatMap((name) => {
    const file = join(directory, name);
    if (statSync(file).isDirectory()) return lfFiles(file);
    return name.endsWith(".lf") ? [file] : [];
  });
}

describe("the lfc dap process", () => {
  it("is `lfc dap` in the workspace folder with the library path in LFC_LIB_PATH", () => {
    const adapter = adapterProcess("/opt/lfc", settings, "/ws", { PATH: "/usr/bin", LFC_LIB_PATH: "/inherited" });
    assert.equal(adapter.command, "/opt/lfc");
    assert.deepEqual(adapter.args, ["dap"]);
    assert.equal(adapter.options.cwd, "/ws");
    assert.equal(adapter.options.env.LFC_LIB_PATH, "/ws/libs:/inherited");
    assert.equal(adapter.options.env.PATH, "/usr/bin");
  });

  it("without a workspace folder inherits the environment unchanged", () => {
    const adapter = adapterProcess("/opt/lfc", settings, undefined, { PATH: "/usr/bin" });
    assert.equal(adapter.options.cwd, undefined);
    assert.deepEqual(adapter.options.env, { PATH: "/usr/bin" });
  });
});

describe("resolveLaunch", () => {
  const active = { path: "/ws/app/sources/app.lf", languageId: "lf" };

  it("debugs the active .lf file when there is no launch.json", () => {
    assert.deepEqual(resolveLaunch({}, active), {
      config: { type: "lf", request: "launch", name: "Debug app", program: "/ws/app/sources/app.lf" },
    });
  });

  it("gives a configuration without a target the active file", () => {
    const resolved = resolveLaunch({ type: "lf", request: "launch", name: "mine", world: "w.toml" }, active);
    assert.deepEqual(resolved, { config: { type: "lf", request: "launch", name: "mine", world: "w.toml", program: active.path } });
  });

  it("passes a configuration with program, stateMachine or test on unchanged", () => {
    const byName = { type: "lf", request: "launch", name: "Franka's", stateMachine: "pick_and_place", stopOnEntry: true };
    assert.deepEqual(resolveLaunch(byName, undefined), { config: byName });
    const byFile = { type: "lf", request: "launch", name: "x", program: "${workspaceFolder}/a.lf", parameter: { a: 1 } };
    assert.deepEqual(resolveLaunch(byFile, undefined), { config: byFile });
    const byTest = { type: "lf", request: "launch", name: "a test", test: "motion_lib/tests/motion_lib.toml", testName: "grip fails" };
    assert.deepEqual(resolveLaunch(byTest, active), { config: byTest }, "a test names its own sources: the active file is not added");
  });

  it("says what is missing when there is nothing to debug", () => {
    for (const editor of [undefined, { path: "/ws/README.md", languageId: "markdown" }]) {
      const resolved = resolveLaunch({}, editor);
      assert.ok("error" in resolved);
      assert.match(resolved.error, /open a \.lf file/);
      assert.match(resolved.error, /`program`/);
      assert.match(resolved.error, /`stateMachine`/);
    }
  });
});

describe("launchForFile (the code lens)", () => {
  const file = "/ws/pick_and_place/sources/pick_and_place.lf";

  it("reuses the launch.json configuration of this file, with its world", () => {
    const configurations = [
      { type: "python", request: "launch", name: "other", program: file },
      { type: "lf", request: "launch", name: "other machine", program: "${workspaceFolder}/x.lf" },
      { type: "lf", request: "launch", name: "pick in the cell", program: "${workspaceFolder}/pick_and_place/sources/pick_and_place.lf", world: "w.toml" },
    ];
    assert.deepEqual(launchForFile(file, "pick_and_place", configurations, "/ws", false), {
      type: "lf",
      request: "launch",
      name: "pick in the cell",
      program: file,
      world: "w.toml",
    });
    const run = launchForFile(file, "pick_and_place", configurations, "/ws", true);
    assert.equal(run.noDebug, true);
    assert.equal(run.world, "w.toml");
  });

  it("matches relative and ${file} programs", () => {
    const relative = [{ type: "lf", request: "launch", name: "rel", program: "pick_and_place/sources/pick_and_place.lf" }];
    assert.equal(launchForFile(file, "p", relative, "/ws", false).name, "rel");
    const current = [{ type: "lf", request: "launch", name: "current", program: "${file}", maxTime: 5 }];
    assert.equal(launchForFile(file, "p", current, "/ws", false).maxTime, 5);
  });

  it("falls back to a plain configuration for the file", () => {
    assert.deepEqual(launchForFile(file, "pick_and_place", [null, 3, { type: "lf" }], "/ws", false), fileLaunch(file, "pick_and_place"));
    assert.deepEqual(launchForFile(file, "pick_and_place", [], undefined, true), {
      type: "lf",
      request: "launch",
      name: "Run pick_and_place",
      program: file,
      noDebug: true,
    });
  });
});

describe("rootState", () => {
  it("finds the root after comments, with its position", () => {
    assert.deepEqual(rootState("-- a comment\n\n  app { -- trailing\n}"), { name: "app", line: 2, column: 2 });
    assert.deepEqual(rootState("wrapper <- library.machine {}"), { name: "wrapper", line: 0, column: 0 });
    assert.deepEqual(rootState("app\n-- between\n{\n}"), { name: "app", line: 0, column: 0 });
  });

  it("finds none when the first code is not a root", () => {
    assert.equal(rootState(""), undefined);
    assert.equal(rootState("-- only a comment"), undefined);
    assert.equal(rootState("port x y\n"), undefined);
    assert.equal(rootState("app\nport x\n"), undefined);
    assert.equal(rootState("1 {"), undefined);
  });

  it("finds the root of every example and corpus source", () => {
    const corpus = corpusSkip() ? [] : lfFiles(referencePlatform);
    const files = [...lfFiles(join(repoRoot, "examples")), ...corpus];
    assert.ok(files.length >= (corpus.length > 0 ? 14 : 3), `${files.length} files`);
    for (const file of files) {
      const text = readFileSync(file, "utf8");
      const root = rootState(text);
      assert.ok(root !== undefined, `no root in ${file}`);
      const line = text.split(/\r?\n/)[root.line];
      assert.equal(line.slice(root.column, root.column + root.name.length), root.name, file);
      // The compiled name Franka's compiler gives the file is its root's name.
      assert.equal(root.name, file.split("/").pop()?.replace(/\.lf$/, ""), file);
    }
  });
});
