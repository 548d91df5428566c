// Franka's corpus for the suites that read it, found as the Rust suites find it: `LFC_CORPUS`,
// else `../shared/corpus` beside the repository. Without it a clone's tests skip those suites
// with one line that says so; with CI set a missing corpus fails (CI must not pass on nothing).
import { existsSync } from "node:fs";
import { join } from "node:path";
import { repoRoot } from "./textmate";

export const corpusRoot = process.env.LFC_CORPUS ? process.env.LFC_CORPUS : join(repoRoot, "..", "shared", "corpus");

/** The reference platform's folder inside the corpus. */
export const referencePlatform = join(corpusRoot, "the_reference_platform");

/** `false` when the corpus is there, else the reason to skip (and with CI set, a failure). */
export function corpusSkip(): string | false {
  if (existsSync(referencePlatform)) return false;
  const ci = process.env.CI !== undefined && !["", "0", "false"].includes(process.env.CI);
  if (ci) throw new Error(`CI is set but Franka's corpus is missing at ${corpusRoot} (set LFC_CORPUS)`);
  const reason = `Franka's corpus is not at ${corpusRoot}; set LFC_CORPUS to the folder of Franka's files to run these tests`;
  console.error(`skipped: ${reason}`);
  return reason;
}
