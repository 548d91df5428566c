// Runs inside the diagram webview: renders the Mermaid text the extension posts.
// The last good diagram stays on screen while the file does not parse.
(function () {
  const titleElement = document.getElementById("title");
  const errorElement = document.getElementById("error");
  const diagramElement = document.getElementById("diagram");
  const sourceElement = document.getElementById("source");
  const dark = document.body.classList.contains("vscode-dark") || document.body.classList.contains("vscode-high-contrast");
  // eslint-disable-next-line no-undef
  mermaid.initialize({ startOnLoad: false, securityLevel: "strict", theme: dark ? "dark" : "default" });
  let renders = 0;

  function showError(message) {
    errorElement.textContent = message;
    errorElement.style.display = message ? "block" : "none";
  }

  window.addEventListener("message", async (event) => {
    const message = event.data;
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
      showError("");
    } catch (error) {
      showError("Mermaid could not draw this diagram: " + (error && error.message ? error.message : String(error)));
      const stray = document.getElementById("d" + id);
      if (stray) stray.remove();
    }
  });
})();
