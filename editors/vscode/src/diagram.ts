// "lfc: Show state machine diagram": asks lfc lsp for `lfc/stateMachineDiagram` and shows the
// Mermaid text rendered in a webview (mermaid is shipped in media/, no CDN), again after every
// edit. DiagramController holds the logic (debounce, stale answers) and is unit-tested;
// the webview plumbing is in extension.ts.

import type { DiagramCoverage } from "./coverage";

export const DIAGRAM_REQUEST = "lfc/stateMachineDiagram";

export interface DiagramParams {
  textDocument: { uri: string };
  state?: string;
  /** What the last coverage run reached in the file, drawn over the diagram. */
  coverage?: DiagramCoverage;
}

export interface DiagramResult {
  mermaid: string;
}

export type DiagramMessage =
  | { type: "diagram"; title: string; mermaid: string }
  | { type: "error"; title: string; message: string };

export interface DiagramSource {
  request(params: DiagramParams): Promise<DiagramResult>;
}

export function diagramParams(uri: string, state?: string): DiagramParams {
  return state === undefined || state === "" ? { textDocument: { uri } } : { textDocument: { uri }, state };
}

function title(uri: string, state?: string): string {
  const name = decodeURIComponent(uri.slice(uri.lastIndexOf("/") + 1));
  return state ? `${name} — ${state}` : name;
}

/** Turns document changes into (debounced) diagram requests and posts the answers in order. */
export class DiagramController {
  private uri: string | undefined;
  private state: string | undefined;
  private timer: ReturnType<typeof setTimeout> | undefined;
  private sequence = 0;

  constructor(
    private readonly source: DiagramSource,
    private readonly post: (message: DiagramMessage) => void,
    private readonly delayMs = 250,
    /** The last coverage run's overlay of a document (by URI), if any. */
    private readonly coverage: (uri: string) => DiagramCoverage | undefined = () => undefined,
  ) {}

  get trackedUri(): string | undefined {
    return this.uri;
  }

  /** Show `uri` (optionally one state, "a.b") now. */
  show(uri: string, state?: string): Promise<void> {
    this.uri = uri;
    this.state = state;
    this.cancelTimer();
    return this.refresh();
  }

  /** A new coverage run: draw the shown document again with it. */
  coverageChanged(): Promise<void> {
    this.cancelTimer();
    return this.refresh();
  }

  /** A document changed: refresh after a pause in typing if it is the one shown. */
  changed(uri: string): void {
    if (uri !== this.uri) return;
    this.cancelTimer();
    this.timer = setTimeout(() => {
      this.timer = undefined;
      void this.refresh();
    }, this.delayMs);
  }

  dispose(): void {
    this.cancelTimer();
    this.uri = undefined;
  }

  private cancelTimer(): void {
    if (this.timer !== undefined) clearTimeout(this.timer);
    this.timer = undefined;
  }

  private async refresh(): Promise<void> {
    const uri = this.uri;
    if (uri === undefined) return;
    const state = this.state;
    const sequence = ++this.sequence;
    try {
      const params = diagramParams(uri, state);
      const coverage = this.coverage(uri);
      if (coverage !== undefined) params.coverage = coverage;
      const result = await this.source.request(params);
      if (sequence !== this.sequence) return; // a newer request is under way
      if (result === null || typeof result !== "object" || typeof result.mermaid !== "string") {
        this.post({ type: "error", title: title(uri, state), message: "lfc lsp sent no diagram for this file." });
        return;
      }
      this.post({ type: "diagram", title: title(uri, state), mermaid: result.mermaid });
    } catch (error) {
      if (sequence !== this.sequence) return;
      const message = error instanceof Error ? error.message : String(error);
      this.post({ type: "error", title: title(uri, state), message });
    }
  }
}

/**
 * Between the controller and the webview: a message posted before the webview's script listens
 * is lost, so nothing is sent until the script says `ready`; then (and on every later `ready`, as
 * after a reload of the webview) the latest message is sent.
 */
export class WebviewChannel {
  private ready = false;
  private latest: DiagramMessage | undefined;

  constructor(private readonly send: (message: DiagramMessage) => void) {}

  post(message: DiagramMessage): void {
    this.latest = message;
    if (this.ready) this.send(message);
  }

  /** A message from the webview. */
  received(message: unknown): void {
    if (message === null || typeof message !== "object" || (message as { type?: unknown }).type !== "ready") return;
    this.ready = true;
    if (this.latest !== undefined) this.send(this.latest);
  }
}

/** The webview page: strict CSP, scripts only from the extension with a nonce. Same markup and
 * style sheet as the page of `lfc graph --format html`. */
export function diagramHtml(options: { cspSource: string; nonce: string; mermaidUri: string; scriptUri: string; styleUri: string }): string {
  const { cspSource, nonce, mermaidUri, scriptUri, styleUri } = options;
  return `<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="UTF-8">
<meta http-equiv="Content-Security-Policy" content="default-src 'none'; img-src ${cspSource} data:; style-src ${cspSource} 'unsafe-inline'; font-src ${cspSource}; script-src 'nonce-${nonce}';">
<meta name="viewport" content="width=device-width, initial-scale=1.0">
<title>State machine diagram</title>
<link rel="stylesheet" href="${styleUri}">
</head>
<body>
<div id="toolbar"><span id="title">Waiting for lfc lsp…</span><span id="legend" title="What the shapes mean"><span class="key first">● first child</span><span class="key link">link ← machine</span><span class="key barrier">barrier</span><span class="key port">port</span></span><span id="controls"><button id="zoom-out" title="Zoom out (-)">−</button><button id="zoom-fit" title="Fit to the panel (0)">Fit</button><button id="zoom-in" title="Zoom in (+)">+</button></span></div>
<div id="error"></div>
<div id="viewport"><div id="diagram"></div></div>
<details><summary>Mermaid source</summary><pre id="source"></pre></details>
<script nonce="${nonce}" src="${mermaidUri}"></script>
<script nonce="${nonce}" src="${scriptUri}"></script>
</body>
</html>`;
}

export function makeNonce(random: () => number = Math.random): string {
  const alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789";
  let nonce = "";
  for (let i = 0; i < 32; i++) nonce += alphabet.charAt(Math.floor(random() * alphabet.length));
  return nonce;
}
