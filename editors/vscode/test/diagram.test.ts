import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import { dirname, join } from "node:path";
import { describe, it, mock } from "node:test";
import { DiagramController, WebviewChannel, diagramHtml, diagramParams, makeNonce, type DiagramMessage, type DiagramParams } from "../src/diagram";
import { CoverageStore, readCoverage } from "../src/coverage";
import { extensionRoot } from "./textmate";

function flush(): Promise<void> {
  return new Promise((resolve) => setImmediate(resolve));
}

describe("diagram controller", () => {
  it("asks for the diagram of the shown file and posts it", async () => {
    const requests: DiagramParams[] = [];
    const posted: DiagramMessage[] = [];
    const controller = new DiagramController(
      { request: async (params) => (requests.push(params), { mermaid: "stateDiagram-v2\n  [*] --> a" }) },
      (message) => posted.push(message),
    );
    await controller.show("file:///ws/app.lf");
    assert.deepEqual(requests, [{ textDocument: { uri: "file:///ws/app.lf" } }]);
    assert.deepEqual(posted, [{ type: "diagram", title: "app.lf", mermaid: "stateDiagram-v2\n  [*] --> a" }]);
    await controller.show("file:///ws/app.lf", "body.inner");
    assert.deepEqual(requests[1], { textDocument: { uri: "file:///ws/app.lf" }, state: "body.inner" });
    assert.equal((posted[1] as { title: string }).title, "app.lf — body.inner");
  });

  it("sends the last coverage run's overlay of the shown file, and asks again after a new run", async () => {
    const requests: DiagramParams[] = [];
    const store = new CoverageStore();
    const controller = new DiagramController(
      { request: async (params) => (requests.push(params), { mermaid: "stateDiagram-v2" }) },
      () => {},
      250,
      (uri) => store.overlayFor(new URL(uri).pathname),
    );
    store.onChange(() => void controller.coverageChanged());
    await controller.show("file:///ws/app.lf");
    assert.equal(requests[0].coverage, undefined);
    const report = {
      version: 1,
      files: [
        {
          file: "app.lf",
          items: [
            { kind: "state", state: "app", line: 1, column: 1, count: 2, preempted: 0 },
            { kind: "state", state: "app.a", line: 3, column: 3, count: 0, preempted: 0 },
            { kind: "port", state: "app", line: 2, column: 3, part: "port#1", port: "done", count: 2 },
          ],
        },
      ],
    };
    store.set(readCoverage([{ text: JSON.stringify(report), cwd: "/ws" }]));
    await flush();
    assert.equal(requests.length, 2);
    assert.deepEqual(requests[1].coverage, { states: { app: 2, "app.a": 0 }, ports: [["app", "done", 2]] });
    // Another file: no overlay.
    await controller.show("file:///ws/other.lf");
    assert.equal(requests[2].coverage, undefined);
  });

  it("refreshes once after a pause in typing, only for the shown file", async () => {
    // Node 20.11+ takes { apis }; the bundled @types/node 20.9 still types the older array form.
    mock.timers.enable({ apis: ["setTimeout"] } as never);
    try {
      let count = 0;
      const controller = new DiagramController(
        { request: async () => ({ mermaid: `v${++count}` }) },
        () => undefined,
        250,
      );
      await controller.show("file:///a.lf");
      assert.equal(count, 1);
      controller.changed("file:///a.lf");
      mock.timers.tick(100);
      controller.changed("file:///a.lf");
      controller.changed("file:///other.lf");
      mock.timers.tick(249);
      await flush();
      assert.equal(count, 1, "still typing");
      mock.timers.tick(1);
      await flush();
      assert.equal(count, 2, "one request for the burst of edits");
      controller.dispose();
      controller.changed("file:///a.lf");
      mock.timers.tick(1000);
      await flush();
      assert.equal(count, 2, "no requests after dispose");
    } finally {
      mock.timers.reset();
    }
  });

  it("drops an answer that a newer request overtook", async () => {
    const resolvers: ((value: { mermaid: string }) => void)[] = [];
    const posted: DiagramMessage[] = [];
    const controller = new DiagramController(
      { request: () => new Promise((resolve) => resolvers.push(resolve)) },
      (message) => posted.push(message),
    );
    const first = controller.show("file:///a.lf");
    const second = controller.show("file:///a.lf");
    resolvers[1]({ mermaid: "new" });
    resolvers[0]({ mermaid: "old" });
    await Promise.all([first, second]);
    assert.deepEqual(
      posted.map((message) => message.type === "diagram" && message.mermaid),
      ["new"],
    );
  });

  it("posts server errors and malformed answers as errors", async () => {
    const posted: DiagramMessage[] = [];
    const failing = new DiagramController({ request: async () => Promise.reject(new Error("no root state")) }, (m) => posted.push(m));
    await failing.show("file:///a.lf");
    const empty = new DiagramController({ request: async () => null as never }, (m) => posted.push(m));
    await empty.show("file:///a.lf");
    assert.deepEqual(posted, [
      { type: "error", title: "a.lf", message: "no root state" },
      { type: "error", title: "a.lf", message: "lfc lsp sent no diagram for this file." },
    ]);
  });

  it("leaves out an empty state", () => {
    assert.deepEqual(diagramParams("file:///a.lf", ""), { textDocument: { uri: "file:///a.lf" } });
  });
});

describe("webview channel", () => {
  const diagram = (mermaid: string): DiagramMessage => ({ type: "diagram", title: "a.lf", mermaid });

  it("holds messages until the webview is ready, then sends the latest", () => {
    const sent: DiagramMessage[] = [];
    const channel = new WebviewChannel((message) => sent.push(message));
    channel.post(diagram("v1"));
    channel.post(diagram("v2"));
    assert.deepEqual(sent, [], "nothing reaches a webview that does not listen yet");
    channel.received({ type: "other" });
    channel.received(null);
    assert.deepEqual(sent, []);
    channel.received({ type: "ready" });
    assert.deepEqual(sent, [diagram("v2")]);
    channel.post(diagram("v3"));
    assert.deepEqual(sent, [diagram("v2"), diagram("v3")], "once ready, messages go straight through");
  });

  it("sends the latest again when a reloaded webview says ready", () => {
    const sent: DiagramMessage[] = [];
    const channel = new WebviewChannel((message) => sent.push(message));
    channel.received({ type: "ready" });
    assert.deepEqual(sent, [], "nothing to send yet");
    channel.post(diagram("v1"));
    channel.received({ type: "ready" });
    assert.deepEqual(sent, [diagram("v1"), diagram("v1")]);
  });
});

describe("diagram page", () => {
  it("ships the mermaid of the npm package (lfc graph --format html inlines the same file)", () => {
    const shipped = readFileSync(join(extensionRoot, "media", "mermaid.min.js"), "utf8");
    const packaged = readFileSync(join(dirname(require.resolve("mermaid/package.json")), "dist", "mermaid.min.js"), "utf8");
    assert.ok(shipped === packaged, "media/mermaid.min.js differs from node_modules/mermaid: run npm run build and commit it");
  });

  it("loads mermaid and its script from the extension under a nonce, nothing remote", () => {
    const nonce = makeNonce();
    assert.match(nonce, /^[A-Za-z0-9]{32}$/);
    const html = diagramHtml({
      cspSource: "vscode-webview://x",
      nonce,
      mermaidUri: "vscode-webview://x/media/mermaid.min.js",
      scriptUri: "vscode-webview://x/media/diagram.js",
      styleUri: "vscode-webview://x/media/diagram.css",
    });
    assert.match(html, new RegExp(`script-src 'nonce-${nonce}'`));
    assert.match(html, /default-src 'none'/);
    assert.match(html, /<script nonce="[^"]+" src="vscode-webview:\/\/x\/media\/mermaid\.min\.js"><\/script>/);
    assert.match(html, /<link rel="stylesheet" href="vscode-webview:\/\/x\/media\/diagram\.css">/);
    assert.match(html, /id="viewport"/);
    assert.doesNotMatch(html, /https?:\/\//, "no CDN or other remote resource");
  });
});
