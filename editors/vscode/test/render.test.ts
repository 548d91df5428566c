// The diagram page for real: the page of `lfc graph --format html` (media/diagram.js, diagram.css
// and the mermaid that the extension ships, inlined; the same diagram code as
// lfc/stateMachineDiagram) in headless Chromium, for every corpus source. Skipped without
// Chromium or an lfc binary.
import { realLfc } from "./realLfc";
import { corpusSkip, referencePlatform } from "./corpus";
import assert from "node:assert/strict";
import { execFileSync } from "node:child_process";
import { existsSync, mkdtempSync, readdirSync, rmSync, statSync } from "node:fs";
import { tmpdir } from "node:os";
import { basename, dirname, join } from "node:path";
import { pathToFileURL } from "node:url";
import { after, describe, it } from "node:test";

function onPath(name: string): string | undefined {
  for (const directory of (process.env.PATH ?? "").split(":")) {
    const candidate = join(directory, name);
    if (directory !== "" && existsSync(candidate)) return candidate;
  }
  return undefined;
}

const chromium = ["chromium", "chromium-browser", "google-chrome"].map(onPath).find((path) => path !== undefined);
const lfc = realLfc;
const skip = chromium === undefined ? "no Chromium on PATH" : lfc === undefined ? "no lfc binary ($LFC_BIN or PATH)" : false;

function corpusSources(): string[] {
  const walk = (directory: string): string[] =>
    readdirSync(directory)
      .sort()
      .flatMap((name) => {
        const path = join(directory, name);
        return statSync(path).isDirectory() ? walk(path) : [path];
      });
  if (corpusSkip()) return [];
  return walk(referencePlatform).filter(
    (path) => path.endsWith(".lf") && basename(dirname(path)) === "sources",
  );
}

describe("diagram page in Chromium", { skip }, () => {
  const work = mkdtempSync(join(tmpdir(), "lfc-render-"));
  // Chromium profiles are ~4 MB each: leave nothing behind.
  after(() => rmSync(work, { recursive: true, force: true }));
  for (const source of corpusSources()) {
    const name = basename(source, ".lf");
    it(`draws ${name}`, () => {
      const page = join(work, `${name}.html`);
      execFileSync(lfc as string, ["graph", source, "--format", "html", "-o", page], { encoding: "utf8" });
      const dom = execFileSync(
        chromium as string,
        [
          "--headless",
          "--no-sandbox",
          "--disable-gpu",
          "--disable-background-networking",
          "--disable-component-update",
          "--disable-sync",
          "--no-first-run",
          `--user-data-dir=${mkdtempSync(join(work, "profile-"))}`,
          "--virtual-time-budget=10000",
          "--dump-dom",
          pathToFileURL(page).toString(),
        ],
        // The DOM holds the inlined mermaid (~3 MB).
        { encoding: "utf8", timeout: 60000, maxBuffer: 64 << 20, stdio: ["ignore", "pipe", "ignore"] },
      );
      const error = /<div id="error"[^>]*>([\s\S]*?)<\/div>/.exec(dom)?.[1] ?? "";
      assert.equal(error, "", "the page shows no error");
      const diagram = /<div id="diagram"[^>]*>([\s\S]*?)<\/div>\s*<\/div>\s*<details/.exec(dom)?.[1] ?? "";
      assert.match(diagram, /^<svg/, "mermaid drew an SVG");
      assert.ok(diagram.includes(`>${name}<`), "the SVG names the root state");
    });
  }
});
