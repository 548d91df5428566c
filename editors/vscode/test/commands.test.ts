// Command wiring without VS Code: a fake Host records what the commands do.
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import { join } from "node:path";
import { describe, it } from "node:test";
import { buildInvocation, bundleFolderOf, checkInvocation, pushInvocation, serverEnvironment, type Invocation, type Settings } from "../src/cli";
import { COMMAND_IDS, registerCommands, type Host } from "../src/commands";
import { DEBUG_COMMAND_IDS } from "../src/launch";
import { extensionRoot } from "./textmate";

const manifest = JSON.parse(readFileSync(join(extensionRoot, "package.json"), "utf8"));

const settings: Settings = { libraryPath: ["libs", "/abs/lib.bundle"], pushTarget: "http://127.0.0.1:7878", pushToken: "" };

class FakeHost implements Host {
  handlers = new Map<string, (...args: unknown[]) => unknown>();
  runs: { command: string; invocation: Invocation }[] = [];
  messages: string[] = [];
  picks: string[][] = [];
  diagrams: (string | undefined)[] = [];
  restarts = 0;
  env: NodeJS.ProcessEnv = { PATH: "/usr/bin" };
  folders = ["/ws"];
  active: { path: string; languageId: string } | undefined;
  files = new Set<string>();
  bundles: string[] = [];
  binary: string | undefined = "/usr/bin/lfc";
  exitCode: number | undefined = 0;
  pickAnswer: string | undefined;
  settingsValue: Settings = settings;

  registerCommand(id: string, handler: (...args: unknown[]) => unknown) {
    assert.ok(!this.handlers.has(id), `${id} registered twice`);
    this.handlers.set(id, handler);
    return { dispose: () => this.handlers.delete(id) };
  }
  workspaceFolders() {
    return this.folders;
  }
  workspaceFolderOf(file: string) {
    return this.folders.find((folder) => file === folder || file.startsWith(folder + "/"));
  }
  activeFile() {
    return this.active;
  }
  settings() {
    return this.settingsValue;
  }
  exists(file: string) {
    return this.files.has(file);
  }
  lfcPath() {
    if (this.binary === undefined) this.messages.push("error: lfc not found");
    return this.binary;
  }
  async run(command: string, invocation: Invocation) {
    this.runs.push({ command, invocation });
    return this.exitCode;
  }
  async findBundleFolders() {
    return this.bundles;
  }
  async pick(items: string[]) {
    this.picks.push(items);
    return this.pickAnswer;
  }
  showInformation(message: string) {
    this.messages.push(`info: ${message}`);
  }
  showError(message: string) {
    this.messages.push(`error: ${message}`);
  }
  async showDiagram(state?: string) {
    this.diagrams.push(state);
  }
  async restartServer() {
    this.restarts++;
  }
  invoke(id: string, ...args: unknown[]) {
    const handler = this.handlers.get(id);
    assert.ok(handler, `${id} is not registered`);
    return handler(...args);
  }
}

describe("command wiring", () => {
  it("registers exactly the commands package.json contributes, with the titles the issue names", () => {
    const host = new FakeHost();
    const disposables = registerCommands(host);
    // The run/debug commands are registered by debugger.ts (test/debugger.test.ts).
    const debugging: string[] = Object.values(DEBUG_COMMAND_IDS);
    const contributed = manifest.contributes.commands
      .map((command: { command: string }) => command.command)
      .filter((id: string) => !debugging.includes(id))
      .sort();
    assert.deepEqual([...host.handlers.keys()].sort(), contributed);
    assert.deepEqual(Object.values(COMMAND_IDS).sort(), contributed);
    const titles = manifest.contributes.commands.map((c: { category: string; title: string }) => `${c.category}: ${c.title}`);
    for (const title of ["lfc: Show state machine diagram", "lfc: Check workspace", "lfc: Build bundle", "lfc: Push bundle"]) {
      assert.ok(titles.includes(title), `missing command "${title}"`);
    }
    disposables.forEach((disposable) => disposable.dispose());
    assert.equal(host.handlers.size, 0);
  });

  it("contributes the settings for the binary, the library path and the push target", () => {
    const properties = manifest.contributes.configuration.properties;
    assert.equal(properties["lfc.path"].type, "string");
    assert.equal(properties["lfc.libraryPath"].type, "array");
    assert.equal(properties["lfc.push.target"].default, "http://127.0.0.1:7878");
    assert.equal(manifest.contributes.languages[0].id, "lf");
    assert.deepEqual(manifest.contributes.languages[0].extensions, [".lf"]);
    assert.equal(manifest.contributes.grammars[0].embeddedLanguages["meta.embedded.block.lua"], "lua");
  });

  it("the problem matcher reads lfc's short format", () => {
    const matcher = manifest.contributes.problemMatchers[0];
    const match = new RegExp(matcher.pattern.regexp).exec("examples/a/sources/a.lf:3:7: error[LF1006] the root has no `-->`");
    assert.ok(match);
    assert.equal(match[matcher.pattern.file], "examples/a/sources/a.lf");
    assert.equal(match[matcher.pattern.line], "3");
    assert.equal(match[matcher.pattern.column], "7");
    assert.equal(match[matcher.pattern.severity], "error");
    assert.equal(match[matcher.pattern.code], "LF1006");
  });

  it("Show state machine diagram and Restart go to the host", async () => {
    const host = new FakeHost();
    registerCommands(host);
    await host.invoke(COMMAND_IDS.showDiagram);
    await host.invoke(COMMAND_IDS.showDiagram, "body.inner");
    await host.invoke(COMMAND_IDS.showDiagram, { fsPath: "/ws/a.lf" });
    await host.invoke(COMMAND_IDS.restartServer);
    assert.deepEqual(host.diagrams, [undefined, "body.inner", undefined], "a string argument is a state path");
    assert.equal(host.restarts, 1);
  });

  it("Check workspace runs lfc check on every folder with the library path", async () => {
    const host = new FakeHost();
    host.folders = ["/ws", "/other"];
    host.exitCode = 0;
    registerCommands(host);
    assert.equal(await host.invoke(COMMAND_IDS.checkWorkspace), 0);
    assert.deepEqual(
      host.runs.map((run) => [run.command, ...run.invocation.args]),
      [
        ["/usr/bin/lfc", "check", "/ws", "--format", "short", "--color", "never"],
        ["/usr/bin/lfc", "check", "/other", "--format", "short", "--color", "never"],
      ],
    );
    assert.equal(host.runs[0].invocation.env.LFC_LIB_PATH, ["/ws/libs", "/abs/lib.bundle"].join(":"));
    assert.deepEqual(host.messages, ["info: lfc check: no errors."]);
  });

  it("Check workspace reports errors (exit 1) and needs a folder and a binary", async () => {
    const host = new FakeHost();
    host.exitCode = 1;
    registerCommands(host);
    assert.equal(await host.invoke(COMMAND_IDS.checkWorkspace), 1);
    assert.match(host.messages[0], /found errors/);

    const noFolder = new FakeHost();
    noFolder.folders = [];
    registerCommands(noFolder);
    await noFolder.invoke(COMMAND_IDS.checkWorkspace);
    assert.equal(noFolder.runs.length, 0);
    assert.match(noFolder.messages[0], /needs an open folder/);

    const noBinary = new FakeHost();
    noBinary.binary = undefined;
    registerCommands(noBinary);
    await noBinary.invoke(COMMAND_IDS.checkWorkspace);
    assert.equal(noBinary.runs.length, 0);
    assert.deepEqual(noBinary.messages, ["error: lfc not found"]);
  });

  it("Build bundle builds the bundle of the active file", async () => {
    const host = new FakeHost();
    host.files.add("/ws/bundles/demo/manifest.json");
    host.active = { path: "/ws/bundles/demo/sources/demo.lf", languageId: "lf" };
    registerCommands(host);
    assert.equal(await host.invoke(COMMAND_IDS.buildBundle), 0);
    assert.deepEqual(host.runs[0].invocation.args, ["bundle", "/ws/bundles/demo"]);
    assert.equal(host.runs[0].invocation.cwd, "/ws");
    assert.deepEqual(host.messages, ["info: Built demo.bundle."]);
    assert.equal(host.picks.length, 0);
  });

  it("Build bundle asks which bundle when the active file is in none", async () => {
    const host = new FakeHost();
    host.bundles = ["/ws/b", "/ws/a"];
    host.pickAnswer = "/ws/b";
    registerCommands(host);
    await host.invoke(COMMAND_IDS.buildBundle);
    assert.deepEqual(host.picks, [["/ws/a", "/ws/b"]]);
    assert.deepEqual(host.runs[0].invocation.args, ["bundle", "/ws/b"]);

    const cancelled = new FakeHost();
    cancelled.bundles = ["/ws/a", "/ws/b"];
    registerCommands(cancelled);
    assert.equal(await cancelled.invoke(COMMAND_IDS.buildBundle), undefined);
    assert.equal(cancelled.runs.length, 0);

    const none = new FakeHost();
    registerCommands(none);
    await none.invoke(COMMAND_IDS.buildBundle);
    assert.equal(none.runs.length, 0);
    assert.match(none.messages[0], /No bundle folder found/);
  });

  it("Push bundle pushes to the configured target, the token in the environment", async () => {
    const host = new FakeHost();
    host.settingsValue = { ...settings, pushTarget: "http://127.0.0.1:9999", pushToken: "secret" };
    host.files.add("/ws/app/manifest.json");
    registerCommands(host);
    assert.equal(await host.invoke(COMMAND_IDS.pushBundle, { fsPath: "/ws/app" }), 0);
    const run = host.runs[0].invocation;
    assert.deepEqual(run.args, ["push", "/ws/app", "--core", "http://127.0.0.1:9999"]);
    assert.equal(run.env.LFC_TOKEN, "secret");
    assert.ok(!run.args.includes("secret"), "the token is not on the command line");
    assert.deepEqual(host.messages, ["info: Pushed app to http://127.0.0.1:9999."]);

    host.exitCode = 1;
    await host.invoke(COMMAND_IDS.pushBundle, "/ws/app");
    assert.match(host.messages[1], /lfc push failed for app/);
  });
});

describe("lfc command lines", () => {
  it("builds check, bundle and push invocations", () => {
    const env = { LFC_LIB_PATH: "/inherited" };
    assert.deepEqual(checkInvocation(settings, "/ws", env).env, { LFC_LIB_PATH: "/ws/libs:/abs/lib.bundle:/inherited" });
    assert.deepEqual(buildInvocation({ ...settings, libraryPath: [] }, "/ws", "/ws/a", {}).env, {});
    const push = pushInvocation({ ...settings, pushTarget: " " }, "/ws", "/ws/a", {});
    assert.deepEqual(push.args, ["push", "/ws/a"], "an empty target leaves the choice to lfc (LFC_CORE, default)");
  });

  it("gives lfc lsp the library path through LFC_LIB_PATH", () => {
    const env = serverEnvironment(settings, "/ws", { PATH: "/bin" });
    assert.equal(env.LFC_LIB_PATH, "/ws/libs:/abs/lib.bundle");
    assert.equal(env.PATH, "/bin");
    assert.equal(serverEnvironment(settings, undefined, { PATH: "/bin" }).LFC_LIB_PATH, undefined);
  });

  it("finds the bundle folder of a file, not above the workspace", () => {
    const files = new Set(["/ws/b/manifest.json", "/manifest.json"]);
    const exists = (file: string) => files.has(file);
    assert.equal(bundleFolderOf("/ws/b/sources/x.lf", "/ws", exists), "/ws/b");
    assert.equal(bundleFolderOf("/ws/b", "/ws", exists), "/ws/b");
    assert.equal(bundleFolderOf("/ws/c/sources/y.lf", "/ws", exists), undefined);
  });
});
