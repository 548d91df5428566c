// The extension's contract with the real `lfc lsp`: started the way extension.ts starts it
// (`lfc lsp`, LFC_LIB_PATH from the settings), spoken to over JSON-RPC on stdio, asked for
// `lfc/stateMachineDiagram` through DiagramController, also after an edit. Needs an lfc binary:
// $LFC_BIN or lfc on PATH (editors/test.sh provides one); skipped without.
import { realLfc } from "./realLfc";
import assert from "node:assert/strict";
import { spawn, type ChildProcessWithoutNullStreams } from "node:child_process";
import { readFileSync } from "node:fs";
import { join } from "node:path";
import { pathToFileURL } from "node:url";
import { after, before, describe, it } from "node:test";
import { createMessageConnection, StreamMessageReader, StreamMessageWriter, type MessageConnection } from "vscode-jsonrpc/node";
import { serverEnvironment } from "../src/cli";
import { DIAGRAM_REQUEST, DiagramController, type DiagramMessage, type DiagramResult } from "../src/diagram";
import { extensionRoot } from "./textmate";

const workspace = join(extensionRoot, "..", "nvim", "test", "fixture");
const demoPath = join(workspace, "demo", "sources", "demo.lf");
const brokenPath = join(workspace, "demo", "sources", "broken.lf");
const demoUri = pathToFileURL(demoPath).toString();
const brokenUri = pathToFileURL(brokenPath).toString();

function findLfc(): string | undefined {
  return realLfc;
}

const lfc = findLfc();

function waitFor<T>(what: string, poll: () => T | undefined, timeoutMs = 30000): Promise<T> {
  const started = Date.now();
  return new Promise((resolve, reject) => {
    const tick = () => {
      const value = poll();
      if (value !== undefined) return resolve(value);
      if (Date.now() - started > timeoutMs) return reject(new Error(`timed out waiting for ${what}`));
      setTimeout(tick, 20);
    };
    tick();
  });
}

interface Diagnostic {
  range: { start: { line: number } };
  code?: string | number;
  message: string;
}

describe("lfc lsp, as the extension starts it", { skip: lfc === undefined ? "no lfc binary ($LFC_BIN or PATH)" : false }, () => {
  let server: ChildProcessWithoutNullStreams;
  let connection: MessageConnection;
  const diagnostics = new Map<string, Diagnostic[]>();
  let stderr = "";

  before(async () => {
    const settings = { libraryPath: ["no-such-library"], pushTarget: "", pushToken: "" };
    server = spawn(lfc as string, ["lsp"], { cwd: workspace, env: serverEnvironment(settings, workspace, process.env) });
    server.stderr.on("data", (chunk) => (stderr += chunk.toString()));
    connection = createMessageConnection(new StreamMessageReader(server.stdout), new StreamMessageWriter(server.stdin));
    connection.onNotification("textDocument/publishDiagnostics", (params: { uri: string; diagnostics: Diagnostic[] }) => {
      diagnostics.set(params.uri, params.diagnostics);
    });
    connection.onRequest(() => null); // workspace/configuration, registerCapability, …
    connection.listen();
    const result = (await connection.sendRequest("initialize", {
      processId: process.pid,
      rootUri: pathToFileURL(workspace).toString(),
      workspaceFolders: [{ uri: pathToFileURL(workspace).toString(), name: "fixture" }],
      capabilities: { textDocument: { publishDiagnostics: {}, definition: {} }, general: { positionEncodings: ["utf-16"] } },
    })) as { capabilities: object };
    assert.ok(result.capabilities, "initialize answered with capabilities");
    await connection.sendNotification("initialized", {});
  });

  after(async () => {
    if (connection !== undefined) {
      try {
        await Promise.race([connection.sendRequest("shutdown"), new Promise((resolve) => setTimeout(resolve, 3000))]);
        await connection.sendNotification("exit");
      } catch {
        // the server may already be gone
      }
      connection.dispose();
    }
    if (server !== undefined && server.exitCode === null) {
      await Promise.race([new Promise((resolve) => server.once("exit", resolve)), new Promise((resolve) => setTimeout(resolve, 3000))]);
      if (server.exitCode === null) server.kill();
    }
  });

  it("publishes lfc's diagnostic on the right line", async () => {
    await connection.sendNotification("textDocument/didOpen", {
      textDocument: { uri: brokenUri, languageId: "lf", version: 1, text: readFileSync(brokenPath, "utf8") },
    });
    const found = await waitFor("a diagnostic on line 3 of broken.lf", () =>
      diagnostics.get(brokenUri)?.find((diagnostic) => diagnostic.range.start.line === 2),
    ).catch((error) => {
      throw new Error(`${error.message}; got ${JSON.stringify(diagnostics.get(brokenUri))}; stderr: ${stderr}`);
    });
    assert.equal(found.code, "LF0015", found.message);
  });

  it("answers lfc/stateMachineDiagram and follows edits", async () => {
    const text = readFileSync(demoPath, "utf8");
    await connection.sendNotification("textDocument/didOpen", {
      textDocument: { uri: demoUri, languageId: "lf", version: 1, text },
    });
    const posted: DiagramMessage[] = [];
    const controller = new DiagramController(
      { request: (params) => connection.sendRequest<DiagramResult>(DIAGRAM_REQUEST, params) },
      (message) => posted.push(message),
      50,
    );
    await controller.show(demoUri);
    assert.equal(posted.length, 1);
    const first = posted[0];
    assert.equal(first.type, "diagram", JSON.stringify(first));
    if (first.type !== "diagram") return;
    assert.match(first.mermaid, /start/);
    assert.match(first.mermaid, /finish/);

    const edited = text.replace(/finish/g, "wrap_up");
    await connection.sendNotification("textDocument/didChange", {
      textDocument: { uri: demoUri, version: 2 },
      contentChanges: [{ text: edited }],
    });
    controller.changed(demoUri);
    const second = await waitFor("the redrawn diagram", () => (posted.length >= 2 ? posted[1] : undefined));
    assert.equal(second.type, "diagram", JSON.stringify(second));
    if (second.type !== "diagram") return;
    assert.match(second.mermaid, /wrap_up/);
    assert.doesNotMatch(second.mermaid, /finish/);
    controller.dispose();
  });

  it("answers a diagram for one state path", async () => {
    const result = await connection.sendRequest<DiagramResult>(DIAGRAM_REQUEST, {
      textDocument: { uri: demoUri },
      state: "start",
    });
    assert.equal(typeof result.mermaid, "string");
  });
});
