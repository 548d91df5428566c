// Copies an lfc binary into bin/ so that the .vsix carries one (the last resort of the binary
// lookup). Source: $LFC_BIN, else the repository's target/release/lfc, else target/debug/lfc.
// Without any, the package is built without a bundled copy and says so.
import { chmodSync, copyFileSync, existsSync, mkdirSync, rmSync } from "node:fs";
import { dirname, join } from "node:path";
import { fileURLToPath } from "node:url";

const root = join(dirname(fileURLToPath(import.meta.url)), "..");
const repository = join(root, "..", "..");
// LFC_BIN_NAME: the name inside the package when it is for another platform (lfc.exe for Windows).
const name = process.env.LFC_BIN_NAME || (process.platform === "win32" ? "lfc.exe" : "lfc");
const candidates = [
  process.env.LFC_BIN,
  join(repository, "target", "release", name),
  join(repository, "target", "debug", name),
].filter((candidate) => candidate !== undefined && candidate !== "");

rmSync(join(root, "bin"), { recursive: true, force: true });
const source = candidates.find((candidate) => existsSync(candidate));
if (source === undefined) {
  console.warn(`bundle-lfc: no lfc binary found (tried ${candidates.join(", ")}); the .vsix will rely on lfc.path or PATH.`);
} else {
  mkdirSync(join(root, "bin"), { recursive: true });
  const target = join(root, "bin", name);
  copyFileSync(source, target);
  chmodSync(target, 0o755);
  console.log(`bundle-lfc: bundled ${source} as bin/${name}`);
}
