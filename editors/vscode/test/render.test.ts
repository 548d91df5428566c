// The diagram page for real: media/diagram.js with the mermaid that the extension ships, in
// headless Chromium, drawing what `lfc graph` (the same diagram code as lfc/stateMachineDiagram)
// makes of every corpus source. Skipped without Chromium or an lfc binary.
import assert from "node:assert/strict";
import { execFileSync } from "node:child_process";
import { existsSync, mkdtempSync, readdirSync, statSync, writeFileSync } from "node:fs";
import { tmpdir } from "node:os";
import { basename, dirname, join } from "node:path";
import { pathToFileURL } from "node:url";
import { describe, it } from "node:test";
import { resolveLfc } from "../src/resolve";
import { extensionRoot, repoRoot } from "./textmate";

function onPath(name: string): string | undefined {
  for (const directory of (process.env.PATH ?? "").split(":")) {
    const candidate = join(directory, name);
    if (directory !== "" && existsSync(candidate)) return candidate;
  }
  return undefined;
}

const chromium = ["chromium", "chromium-browser", "google-chrome"].map(onPath).find((path) => path !== undefined);
const lfcResolution = resolveLfc({
  configuredPath: process.env.LFC_BIN ?? "",
  env: process.env,
  platform: process.platform,
  extensionPath: join(extensionRoot, "no-bundled-copy-in-tests"),
});
const lfc = lfcResolution.found ? lfcResolution.path : undefined;
const skip = chromium === undefined ? "no Chromium on PATH" : lfc === undefined ? "no lfc binary ($LFC_BIN or PATH)" : false;

function corpusSources(): string[] {
  const walk = (directory: string): string[] =>
    readdirSync(directory)
      .sort()
      .flatMap((name) => {
        const path = join(directory, name);
        return statSync(path).isDirectory() ? walk(path) : [path];
      });
  return walk(join(repoRoot, "..", "shared", "corpus", "the_reference_platform")).filter(
    (path) => path.endsWith(".lf") && basename(dirname(path)) === "sources",
  );
}

describe("diagram page in Chromium", { skip }, () => {
  const mermaid = join(dirname(require.resolve("mermaid/package.json")), "dist", "mermaid.min.js");
  const script = join(extensionRoot, "media", "diagram.js");
  const work = mkdtempSync(join(tmpdir(), "lfc-render-"));
  for (const source of corpusSources()) {
    const name = basename(source, ".lf");
    it(`draws ${name}`, () => {
      const text = execFileSync(lfc as string, ["graph", source], { encoding: "utf8" });
      assert.match(text, /^stateDiagram/);
      const page = join(work, `${name}.html`);
      writeFileSync(
        page,
        `<!DOCTYPE html><html><head><meta charset="UTF-8"></head><body class="vscode-light">
<div id="title"></div><div id="error"></div><div id="diagram"></div><pre id="source"></pre>
<script src="${pathToFileURL(mermaid)}"></script><script src="${pathToFileURL(script)}"></script>
<script>window.postMessage(${JSON.stringify({ type: "diagram", title: name, mermaid: text })}, "*");</script>
</body></html>`,
      );
      const dom = execFileSync(
        chromium as string,
        ["--headless", "--no-sandbox", "--disable-gpu", "--allow-file-access-from-files", "--virtual-time-budget=10000", "--dump-dom", pathToFileURL(page).toString()],
        { encoding: "utf8", timeout: 60000, stdio: ["ignore", "pipe", "ignore"] },
      );
      const error = /<div id="error"[^>]*>([\s\S]*?)<\/div>/.exec(dom)?.[1] ?? "";
      assert.equal(error, "", "the page shows no error");
      const diagram = /<div id="diagram">([\s\S]*?)<\/div>\s*<pre/.exec(dom)?.[1] ?? "";
      assert.match(diagram, /^<svg/, "mermaid drew an SVG");
      assert.ok(diagram.includes(name), "the SVG names the root state");
    });
  }
});
