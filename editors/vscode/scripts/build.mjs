// Builds the extension with esbuild.
//   node scripts/build.mjs               dist/extension.js (with source map) + media/mermaid.min.js
//   node scripts/build.mjs --production  the same, minified, no source map (what `npm run package` ships)
//   node scripts/build.mjs --tests       only out/test/*.test.js for `node --test`
import { build } from "esbuild";
import { copyFileSync, mkdirSync, readdirSync, rmSync } from "node:fs";
import { dirname, join } from "node:path";
import { createRequire } from "node:module";
import { fileURLToPath } from "node:url";

const root = join(dirname(fileURLToPath(import.meta.url)), "..");
const production = process.argv.includes("--production");
const tests = process.argv.includes("--tests");
const require = createRequire(import.meta.url);

if (!tests) {
await build({
  entryPoints: [join(root, "src/extension.ts")],
  outfile: join(root, "dist/extension.js"),
  bundle: true,
  platform: "node",
  format: "cjs",
  target: "node18",
  external: ["vscode"],
  minify: production,
  sourcemap: !production,
  logLevel: "warning",
});

// Mermaid runs inside the diagram webview; it is shipped in the extension, never loaded from a CDN.
// The copy is committed (lfc graph --format html inlines it from there); npm keeps it current.
mkdirSync(join(root, "media"), { recursive: true });
copyFileSync(
  join(dirname(require.resolve("mermaid/package.json")), "dist/mermaid.min.js"),
  join(root, "media/mermaid.min.js"),
);
}

if (tests) {
  rmSync(join(root, "out"), { recursive: true, force: true });
  const entryPoints = readdirSync(join(root, "test"))
    .filter((name) => name.endsWith(".test.ts"))
    .map((name) => join(root, "test", name));
  await build({
    entryPoints,
    outdir: join(root, "out/test"),
    bundle: true,
    platform: "node",
    format: "cjs",
    target: "node18",
    packages: "external",
    sourcemap: "inline",
    logLevel: "warning",
  });
}
