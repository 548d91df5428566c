// "lfc: Show state machine diagram": asks lfc lsp for `lfc/stateMachineDiagram` and shows the
// Mermaid text rendered in a webview (mermaid is shipped in media/, no CDN), again after every
// edit. DiagramController holds the logic (debounce, stale answers) and is unit-tested;
// the webview plumbing is in extension.ts.

export const DIAGRAM_REQUEST = "lfc/stateMachineDiagram";

export interface DiagramParams {
  textDocument: { uri: string };
  state?: string;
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
      const result = await this.source.request(diagramParams(uri, state));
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

/** The webview page: strict CSP, scripts only from the extension with a nonce. */
export function diagramHtml(options: { cspSource: string; nonce: string; mermaidUri: string; scriptUri: string }): string {
  const { cspSource, nonce, mermaidUri, scriptUri } = options;
  return `<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="UTF-8">
<meta http-equiv="Content-Security-Policy" content="default-src 'none'; img-src ${cspSource} data:; style-src ${cspSource} 'unsafe-inline'; font-src ${cspSource}; script-src 'nonce-${nonce}';">
<meta name="viewport" content="width=device-width, initial-scale=1.0">
<title>State machine diagram</title>
<style>
  body { padding: 0.5rem 1rem; color: var(--vscode-foreground); background: var(--vscode-editor-background); font-family: var(--vscode-font-family); }
  #title { font-weight: 600; margin-bottom: 0.5rem; }
  #error { display: none; color: var(--vscode-errorForeground); white-space: pre-wrap; margin-bottom: 0.5rem; }
  #diagram svg { max-width: 100%; height: auto; }
  details { margin-top: 1rem; }
  pre { white-space: pre-wrap; font-family: var(--vscode-editor-font-family); }
</style>
</head>
<body>
<div id="title">Waiting for lfc lsp…</div>
<div id="error"></div>
<div id="diagram"></div>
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
