// media/diagram.js, the script of the diagram webview, run in a VM with a minimal DOM and a
// stand-in for mermaid: it must say ready, render posted diagrams, keep the last good one on
// errors, ignore malformed messages, and fit, zoom and pan. (The page in a real browser:
// render.test.ts and tests/cli/graph_html.rs.)
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import { join } from "node:path";
import { describe, it } from "node:test";
import * as vm from "node:vm";
import { extensionRoot } from "./textmate";

type Listener = (event: Record<string, unknown>) => void;

interface FakeElement {
  id: string;
  textContent: string;
  innerHTML: string;
  style: { display: string; transform?: string; maxWidth?: string };
  removed?: boolean;
  remove(): void;
  listeners: Map<string, Listener>;
  addEventListener(type: string, listener: Listener): void;
  clientWidth: number;
  clientHeight: number;
  getBoundingClientRect(): { left: number; top: number; width: number; height: number };
  querySelector(selector: string): unknown;
}

/** A drawn SVG of 1000 × 2000 (its viewBox), as mermaid leaves it. */
function fakeSvg() {
  const attributes = new Map<string, string>();
  return {
    viewBox: { baseVal: { width: 1000, height: 2000 } },
    style: { maxWidth: "1000px" },
    attributes,
    setAttribute: (name: string, value: string) => attributes.set(name, value),
    getBoundingClientRect: () => ({ width: 1000, height: 2000 }),
  };
}

function element(id: string): FakeElement {
  const listeners = new Map<string, Listener>();
  const self: FakeElement = {
    id,
    textContent: "",
    innerHTML: "",
    style: { display: "" },
    remove() {
      this.removed = true;
    },
    listeners,
    addEventListener: (type, listener) => listeners.set(type, listener),
    clientWidth: 416,
    clientHeight: 516,
    getBoundingClientRect: () => ({ left: 0, top: 0, width: 416, height: 516 }),
    querySelector: () => undefined,
  };
  return self;
}

function loadWebview(
  render: (id: string, text: string) => Promise<{ svg: string }>,
  host: { vscode?: boolean; bodyClass?: string; source?: string; title?: string } = { vscode: true },
) {
  const elements = new Map(
    ["title", "error", "diagram", "source", "viewport", "zoom-in", "zoom-out", "zoom-fit"].map((id) => [id, element(id)]),
  );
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

  it("fits a tall diagram to the panel, zooms about the centre and pans by dragging", async () => {
    const svg = fakeSvg();
    const view = loadWebview(async () => ({ svg: "<svg/>" }));
    const diagram = view.elements.get("diagram") as FakeElement;
    diagram.querySelector = (selector: string) => (selector === "svg" && diagram.innerHTML !== "" ? svg : null);
    await view.post({ type: "diagram", title: "a.lf", mermaid: "tall" });
    // natural size, then transformed: 1000 × 2000 into 400 × 500 (16 px of margin) is scale 0.25
    assert.equal(svg.attributes.get("width"), "1000");
    assert.equal(svg.attributes.get("height"), "2000");
    assert.equal(svg.style.maxWidth, "none");
    assert.equal(diagram.style.transform, "translate(83px, 8px) scale(0.25)");
    const click = (id: string) => view.elements.get(id)?.listeners.get("click")?.({});
    click("zoom-in");
    // the centre (208, 258) stays put: x = 208 - (208 - 83) * 1.25, y = 258 - (258 - 8) * 1.25
    assert.equal(diagram.style.transform, "translate(51.75px, -54.5px) scale(0.3125)");
    const viewport = view.elements.get("viewport") as FakeElement;
    viewport.listeners.get("pointerdown")?.({ button: 0, clientX: 100, clientY: 100, pointerId: 1 });
    viewport.listeners.get("pointermove")?.({ clientX: 130, clientY: 90 });
    viewport.listeners.get("pointerup")?.({});
    viewport.listeners.get("pointermove")?.({ clientX: 500, clientY: 500 });
    assert.equal(diagram.style.transform, "translate(81.75px, -64.5px) scale(0.3125)", "moved by the drag only");
    // zoomed by the user: a redraw keeps the view; Fit fits again
    await view.post({ type: "diagram", title: "a.lf", mermaid: "tall, edited" });
    assert.equal(diagram.style.transform, "translate(81.75px, -64.5px) scale(0.3125)");
    click("zoom-fit");
    assert.equal(diagram.style.transform, "translate(83px, 8px) scale(0.25)");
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
