// media/diagram.js, the script of the diagram webview, run in a VM with a minimal DOM and a
// stand-in for mermaid: it must render posted diagrams, keep the last good one on errors and
// ignore malformed messages.
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import { join } from "node:path";
import { describe, it } from "node:test";
import * as vm from "node:vm";
import { extensionRoot } from "./textmate";

interface FakeElement {
  id: string;
  textContent: string;
  innerHTML: string;
  style: { display: string };
  removed?: boolean;
  remove(): void;
}

function element(id: string): FakeElement {
  return {
    id,
    textContent: "",
    innerHTML: "",
    style: { display: "" },
    remove() {
      this.removed = true;
    },
  };
}

function loadWebview(
  render: (id: string, text: string) => Promise<{ svg: string }>,
  host: { vscode?: boolean; bodyClass?: string; source?: string; title?: string } = { vscode: true },
) {
  const elements = new Map(["title", "error", "diagram", "source"].map((id) => [id, element(id)]));
  (elements.get("source") as FakeElement).textContent = host.source ?? "";
  (elements.get("title") as FakeElement).textContent = host.title ?? "";
  let listener: ((event: { data: unknown }) => Promise<void>) | undefined;
  const initialized: unknown[] = [];
  const toExtension: unknown[] = [];
  const bodyClass = host.bodyClass ?? "vscode-dark";
  const context: Record<string, unknown> = {
    document: {
      getElementById: (id: string) => elements.get(id) ?? null,
      body: { classList: { contains: (name: string) => name === bodyClass, add() {}, remove() {} } },
    },
    window: {
      addEventListener: (type: string, handler: typeof listener) => {
        if (type === "message") listener = handler;
      },
    },
    mermaid: { initialize: (config: unknown) => initialized.push(config), render },
  };
  if (host.vscode) context.acquireVsCodeApi = () => ({ postMessage: (message: unknown) => toExtension.push(message) });
  vm.runInNewContext(readFileSync(join(extensionRoot, "media", "diagram.js"), "utf8"), context);
  assert.ok(listener, "the script listens for messages");
  return {
    elements,
    initialized,
    toExtension,
    post: (data: unknown) => (listener as NonNullable<typeof listener>)({ data }),
  };
}

describe("diagram webview script", () => {
  it("renders a posted diagram with mermaid in the editor's theme", async () => {
    const calls: string[] = [];
    const view = loadWebview(async (_id, text) => (calls.push(text), { svg: `<svg>${text}</svg>` }));
    // objects made inside the VM have its prototypes: compare their JSON
    assert.deepEqual(JSON.parse(JSON.stringify(view.initialized)), [{ startOnLoad: false, securityLevel: "strict", theme: "dark" }]);
    await view.post({ type: "diagram", title: "app.lf", mermaid: "stateDiagram-v2\n  [*] --> a" });
    assert.deepEqual(calls, ["stateDiagram-v2\n  [*] --> a"]);
    assert.equal(view.elements.get("diagram")?.innerHTML, "<svg>stateDiagram-v2\n  [*] --> a</svg>");
    assert.equal(view.elements.get("title")?.textContent, "app.lf");
    assert.equal(view.elements.get("source")?.textContent, "stateDiagram-v2\n  [*] --> a");
    assert.equal(view.elements.get("error")?.style.display, "none");
  });

  it("keeps the last good diagram when the server or mermaid fails", async () => {
    let fail = false;
    const view = loadWebview(async (_id, text) => {
      if (fail) throw new Error("Parse error on line 2");
      return { svg: `<svg>${text}</svg>` };
    });
    await view.post({ type: "diagram", title: "a.lf", mermaid: "good" });
    await view.post({ type: "error", title: "a.lf", message: "no root state" });
    assert.equal(view.elements.get("diagram")?.innerHTML, "<svg>good</svg>");
    assert.equal(view.elements.get("error")?.textContent, "no root state");
    assert.equal(view.elements.get("error")?.style.display, "block");
    fail = true;
    await view.post({ type: "diagram", title: "a.lf", mermaid: "bad" });
    assert.equal(view.elements.get("diagram")?.innerHTML, "<svg>good</svg>");
    assert.match(view.elements.get("error")?.textContent ?? "", /Mermaid could not draw this diagram: Parse error on line 2/);
    fail = false;
    await view.post({ type: "diagram", title: "a.lf", mermaid: "fixed" });
    assert.equal(view.elements.get("diagram")?.innerHTML, "<svg>fixed</svg>");
    assert.equal(view.elements.get("error")?.style.display, "none");
  });

  it("tells the extension it is ready once it listens", () => {
    const view = loadWebview(async () => ({ svg: "<svg/>" }));
    // objects made inside the VM have its prototypes: compare their JSON
    assert.deepEqual(JSON.parse(JSON.stringify(view.toExtension)), [{ type: "ready" }]);
  });

  it("on the page of lfc graph, draws the source the page carries", async () => {
    const calls: string[] = [];
    const view = loadWebview(async (_id, text) => (calls.push(text), { svg: `<svg>${text}</svg>` }), {
      bodyClass: "lfc-page",
      source: "stateDiagram-v2\n  [*] --> a",
      title: "app",
    });
    await new Promise((resolve) => setImmediate(resolve));
    assert.deepEqual(calls, ["stateDiagram-v2\n  [*] --> a"]);
    assert.equal(view.elements.get("diagram")?.innerHTML, "<svg>stateDiagram-v2\n  [*] --> a</svg>");
    assert.deepEqual(view.toExtension, [], "no extension to talk to");
    assert.deepEqual(JSON.parse(JSON.stringify(view.initialized)), [{ startOnLoad: false, securityLevel: "strict", theme: "default" }]);
  });

  it("ignores messages that are not diagrams or errors", async () => {
    let renders = 0;
    const view = loadWebview(async () => (renders++, { svg: "<svg/>" }));
    await view.post(null);
    await view.post("text");
    await view.post({ type: "other" });
    assert.equal(renders, 0);
    assert.equal(view.elements.get("diagram")?.innerHTML, "");
  });
});
