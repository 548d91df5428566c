// The real lfc binary for the contract tests, found as the extension finds it ($LFC_BIN as
// `lfc.path`, else PATH; never a copy bundled in the extension), and the reason to skip a
// suite without it.
import { spawnSync } from "node:child_process";
import { join } from "node:path";
import { resolveLfc } from "../src/resolve";
import { extensionRoot } from "./textmate";

const resolution = resolveLfc({
  configuredPath: process.env.LFC_BIN ?? "",
  env: process.env,
  platform: process.platform,
  extensionPath: join(extensionRoot, "no-bundled-copy-in-tests"),
});

/** The binary, or undefined when there is none. */
export const realLfc: string | undefined = resolution.found ? resolution.path : undefined;

/** `false` when the real lfc is there (and has `subcommand`, when given), else why to skip. */
export function skipWithoutLfc(subcommand?: string): string | false {
  if (realLfc === undefined) return "no lfc binary ($LFC_BIN or PATH)";
  if (subcommand !== undefined && spawnSync(realLfc, [subcommand, "--help"], { stdio: "ignore" }).status !== 0) {
    return `this lfc has no \`${subcommand}\` subcommand`;
  }
  return false;
}
