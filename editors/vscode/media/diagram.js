// The diagram view: renders Mermaid text with the bundled mermaid, fits it to the window and lets
// the user zoom (wheel, buttons, + - 0 keys) and pan (drag). Shared by the VS Code webview (which
// says "ready" to the extension and then draws what it is sent) and the page of
// `lfc graph --format html` (body class `lfc-page`, which draws the source it carries).
// The last good diagram stays on screen while the file does not parse.
(function () {
  const titleElement = document.getElementById("title");
  const errorElement = document.getElementById("error");
  const viewport = document.getElementById("viewport");
  const diagramElement = document.getElementById("diagram");
  const sourceElement = document.getElementById("source");
  const classes = document.body.classList;
  const dark = classes.contains("vscode-dark") || classes.contains("vscode-high-contrast");
  // eslint-disable-next-line no-undef
  mermaid.initialize({ startOnLoad: false, securityLevel: "strict", theme: dark ? "dark" : "default" });
  let renders = 0;

  // The view: the diagram is drawn at its natural size and transformed. `fitted` stays true
  // until the user zooms or pans, and while it is, a new diagram or a resize fits again.
  const view = { scale: 1, x: 0, y: 0, fitted: true };
  const MIN_SCALE = 0.1;
  const MAX_SCALE = 8;

  function svgElement() {
    return typeof diagramElement.querySelector === "function" ? diagramElement.querySelector("svg") : null;
  }

  function naturalSize(svg) {
    const box = svg.viewBox && svg.viewBox.baseVal;
    if (box && box.width > 0 && box.height > 0) return { width: box.width, height: box.height };
    const rect = svg.getBoundingClientRect();
    return { width: rect.width || 1, height: rect.height || 1 };
  }

  function apply() {
    diagramElement.style.transform = `translate(${view.x}px, ${view.y}px) scale(${view.scale})`;
  }

  function fit() {
    const svg = svgElement();
    if (!svg || !viewport) return;
    const { width, height } = naturalSize(svg);
    const room = { width: Math.max(viewport.clientWidth - 16, 1), height: Math.max(viewport.clientHeight - 16, 1) };
    view.scale = Math.min(room.width / width, room.height / height, 1.5);
    view.x = (viewport.clientWidth - width * view.scale) / 2;
    view.y = (viewport.clientHeight - height * view.scale) / 2;
    view.fitted = true;
    apply();
  }

  /** Zooms by `factor` keeping the point (px, py) of the viewport in place. */
  function zoomAt(factor, px, py) {
    const scale = Math.min(MAX_SCALE, Math.max(MIN_SCALE, view.scale * factor));
    view.x = px - ((px - view.x) * scale) / view.scale;
    view.y = py - ((py - view.y) * scale) / view.scale;
    view.scale = scale;
    view.fitted = false;
    apply();
  }

  function zoomCentre(factor) {
    zoomAt(factor, viewport ? viewport.clientWidth / 2 : 0, viewport ? viewport.clientHeight / 2 : 0);
  }

  /** Draws the SVG at its natural size so that the transform alone decides what is seen. */
  function prepare(svg) {
    const { width, height } = naturalSize(svg);
    svg.setAttribute("width", String(width));
    svg.setAttribute("height", String(height));
    svg.style.maxWidth = "none";
  }

  function showError(message) {
    errorElement.textContent = message;
    errorElement.style.display = message ? "block" : "none";
  }

  async function show(message) {
    if (!message || typeof message !== "object") return;
    titleElement.textContent = message.title || "";
    if (message.type === "error") {
      showError(message.message);
      return;
    }
    if (message.type !== "diagram") return;
    sourceElement.textContent = message.mermaid;
    const id = "lfc-diagram-" + ++renders;
    try {
      // eslint-disable-next-line no-undef
      const { svg } = await mermaid.render(id, message.mermaid);
      if (id !== "lfc-diagram-" + renders) return;
      diagramElement.innerHTML = svg;
      const drawn = svgElement();
      if (drawn) {
        prepare(drawn);
        if (view.fitted) fit();
        else apply();
      }
      showError("");
    } catch (error) {
      showError("Mermaid could not draw this diagram: " + (error && error.message ? error.message : String(error)));
      const stray = document.getElementById("d" + id);
      if (stray) stray.remove();
    }
  }

  function on(element, type, handler, options) {
    if (element && typeof element.addEventListener === "function") element.addEventListener(type, handler, options);
  }

  on(document.getElementById("zoom-in"), "click", () => zoomCentre(1.25));
  on(document.getElementById("zoom-out"), "click", () => zoomCentre(0.8));
  on(document.getElementById("zoom-fit"), "click", fit);
  on(
    viewport,
    "wheel",
    (event) => {
      event.preventDefault();
      const rect = viewport.getBoundingClientRect();
      zoomAt(Math.exp(-event.deltaY * 0.0015), event.clientX - rect.left, event.clientY - rect.top);
    },
    { passive: false },
  );
  let drag = undefined;
  on(viewport, "pointerdown", (event) => {
    if (event.button !== 0) return;
    drag = { x: event.clientX - view.x, y: event.clientY - view.y };
    if (typeof viewport.setPointerCapture === "function") viewport.setPointerCapture(event.pointerId);
    classes.add("panning");
  });
  on(viewport, "pointermove", (event) => {
    if (!drag) return;
    view.x = event.clientX - drag.x;
    view.y = event.clientY - drag.y;
    view.fitted = false;
    apply();
  });
  const endDrag = () => {
    drag = undefined;
    classes.remove("panning");
  };
  on(viewport, "pointerup", endDrag);
  on(viewport, "pointercancel", endDrag);
  on(window, "keydown", (event) => {
    if (event.target && event.target.tagName === "INPUT") return;
    if (event.key === "+" || event.key === "=") zoomCentre(1.25);
    else if (event.key === "-") zoomCentre(0.8);
    else if (event.key === "0") fit();
  });
  on(window, "resize", () => {
    if (view.fitted) fit();
  });

  window.addEventListener("message", (event) => show(event.data));

  // eslint-disable-next-line no-undef
  const vscode = typeof acquireVsCodeApi === "function" ? acquireVsCodeApi() : undefined;
  if (vscode) {
    // Messages posted before this script listened are lost: ask for the latest diagram now.
    vscode.postMessage({ type: "ready" });
  } else if (classes.contains("lfc-page") && sourceElement.textContent) {
    void show({ type: "diagram", title: titleElement.textContent, mermaid: sourceElement.textContent });
  }
})();
