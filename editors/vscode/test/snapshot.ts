// Snapshot files for the tests: test/__snapshots__/<name>.snap, committed.
// Missing snapshots are written on a developer machine and fail under CI=true; UPDATE_SNAPSHOTS=1
// rewrites them.
import assert from "node:assert/strict";
import { existsSync, mkdirSync, readFileSync, writeFileSync } from "node:fs";
import { join } from "node:path";
import { extensionRoot } from "./textmate";

const directory = join(extensionRoot, "test", "__snapshots__");

export function matchSnapshot(name: string, actual: string): void {
  const path = join(directory, `${name}.snap`);
  const update = process.env.UPDATE_SNAPSHOTS === "1";
  const ci = process.env.CI === "true" || process.env.CI === "1";
  if (update || (!existsSync(path) && !ci)) {
    mkdirSync(directory, { recursive: true });
    writeFileSync(path, actual);
    return;
  }
  assert.ok(existsSync(path), `snapshot ${path} is missing (run with UPDATE_SNAPSHOTS=1)`);
  assert.equal(actual, readFileSync(path, "utf8"), `snapshot ${name} differs (UPDATE_SNAPSHOTS=1 rewrites it)`);
}
