import assert from "node:assert/strict";
import { chmodSync, mkdirSync, mkdtempSync, writeFileSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { describe, it } from "node:test";
import { expandConfiguredPath, isExecutableFile, notFoundAdvice, pathDirectories, resolveLfc } from "../src/resolve";

function fakeDisk(executables: string[]): (file: string) => boolean {
  const set = new Set(executables);
  return (file) => set.has(file);
}

const base = { platform: "linux" as const, extensionPath: "/ext" };

describe("binary resolution", () => {
  it("prefers the lfc.path setting over PATH and the bundled copy", () => {
    const result = resolveLfc({
      ...base,
      configuredPath: "/opt/lfc/bin/lfc",
      env: { PATH: "/usr/bin" },
      isExecutable: fakeDisk(["/opt/lfc/bin/lfc", "/usr/bin/lfc", "/ext/bin/lfc"]),
    });
    assert.deepEqual(result, { found: true, path: "/opt/lfc/bin/lfc", source: "setting" });
  });

  it("reports a setting that points nowhere instead of falling back silently", () => {
    const result = resolveLfc({
      ...base,
      configuredPath: "/missing/lfc",
      env: { PATH: "/usr/bin" },
      isExecutable: fakeDisk(["/usr/bin/lfc"]),
    });
    assert.equal(result.found, false);
    if (result.found) return;
    assert.match(result.message, /lfc\.path points to "\/missing\/lfc"/);
    assert.deepEqual(notFoundAdvice(result).actions, ["Open Settings", "Retry"]);
  });

  it("expands ~ and ${workspaceFolder} in the setting", () => {
    const isExecutable = fakeDisk(["/home/u/.cargo/bin/lfc", "/ws/target/debug/lfc"]);
    const env = { HOME: "/home/u", PATH: "" };
    assert.equal(
      resolveLfc({ ...base, configuredPath: "~/.cargo/bin/lfc", env, isExecutable }).found && "ok",
      "ok",
    );
    const result = resolveLfc({
      ...base,
      configuredPath: "${workspaceFolder}/target/debug/lfc",
      env,
      workspaceFolder: "/ws",
      isExecutable,
    });
    assert.deepEqual(result, { found: true, path: "/ws/target/debug/lfc", source: "setting" });
    assert.equal(expandConfiguredPath("target/debug/lfc", env, "linux", "/ws"), "/ws/target/debug/lfc");
  });

  it("looks a bare name in the setting up on PATH", () => {
    const result = resolveLfc({
      ...base,
      configuredPath: "lfc-nightly",
      env: { PATH: "/a:/b" },
      isExecutable: fakeDisk(["/b/lfc-nightly"]),
    });
    assert.deepEqual(result, { found: true, path: "/b/lfc-nightly", source: "setting" });
  });

  it("takes the first lfc on PATH in order", () => {
    const result = resolveLfc({
      ...base,
      configuredPath: "",
      env: { PATH: "/first::/second" },
      isExecutable: fakeDisk(["/second/lfc", "/ext/bin/lfc"]),
    });
    assert.deepEqual(result, { found: true, path: "/second/lfc", source: "PATH" });
  });

  it("falls back to the bundled copy", () => {
    const result = resolveLfc({ ...base, configuredPath: "  ", env: { PATH: "/usr/bin" }, isExecutable: fakeDisk(["/ext/bin/lfc"]) });
    assert.deepEqual(result, { found: true, path: "/ext/bin/lfc", source: "bundled" });
  });

  it("says what was searched and offers a fix when nothing is found", () => {
    const result = resolveLfc({ ...base, configuredPath: "", env: { PATH: "/a:/b" }, isExecutable: fakeDisk([]) });
    assert.equal(result.found, false);
    if (result.found) return;
    assert.deepEqual(result.searched, ["/a/lfc", "/b/lfc", "/ext/bin/lfc"]);
    const advice = notFoundAdvice(result);
    assert.match(advice.message, /lfc was not found/);
    assert.match(advice.message, /cargo install --path crates\/lfc/);
    assert.match(advice.message, /lfc\.path/);
    assert.deepEqual(advice.actions, ["Set lfc.path", "Open Install Guide", "Retry"]);
  });

  it("uses Path, PATHEXT and lfc.exe on Windows", () => {
    const env = { Path: "C:\\tools;C:\\cargo\\bin", PATHEXT: ".COM;.EXE" };
    assert.deepEqual(pathDirectories(env, "win32"), ["C:\\tools", "C:\\cargo\\bin"]);
    const result = resolveLfc({
      configuredPath: "",
      env,
      platform: "win32",
      extensionPath: "C:\\ext",
      isExecutable: fakeDisk(["C:\\cargo\\bin\\lfc.exe"]),
    });
    assert.deepEqual(result, { found: true, path: "C:\\cargo\\bin\\lfc.exe", source: "PATH" });
    const bundled = resolveLfc({
      configuredPath: "",
      env: {},
      platform: "win32",
      extensionPath: "C:\\ext",
      isExecutable: fakeDisk(["C:\\ext\\bin\\lfc.exe"]),
    });
    assert.deepEqual(bundled, { found: true, path: "C:\\ext\\bin\\lfc.exe", source: "bundled" });
  });

  it("checks the real disk: executable files only", { skip: process.platform === "win32" }, () => {
    const directory = mkdtempSync(join(tmpdir(), "lfc-resolve-"));
    const executable = join(directory, "lfc");
    const plain = join(directory, "plain");
    writeFileSync(executable, "#!/bin/sh\n");
    chmodSync(executable, 0o755);
    writeFileSync(plain, "");
    chmodSync(plain, 0o644);
    mkdirSync(join(directory, "folder"));
    assert.equal(isExecutableFile(executable), true);
    assert.equal(isExecutableFile(plain), false);
    assert.equal(isExecutableFile(join(directory, "folder")), false);
    assert.equal(isExecutableFile(join(directory, "missing")), false);
    const result = resolveLfc({ ...base, configuredPath: "", env: { PATH: directory } });
    assert.deepEqual(result, { found: true, path: executable, source: "PATH" });
  });
});
