// A screenshot of the real VS Code (code-server from ../shared/tools/vscode-browser/, started
// by its start.sh) after a sequence of steps, for the pictures shoot.js's one command cannot
// reach (a debug stop with a table opened, the Testing view after a run, Run with Coverage,
// explore's Problems and quick fix).
// usage: NODE_PATH=DIR/node_modules node docs/tools/vscode-steps.js PORT WORKSPACE FILE OUT.png STEP…
//   STEP: command:TITLE (a command-palette entry) · wait:MS · key:KEYS (e.g. key:Control+.) ·
//         goto:LINE[:COL] (Ctrl+G in the editor) · expand:NAME (click the Variables view's row
//         of NAME, which keys cannot reach)
const puppeteer = require("puppeteer-core");
const [port, workspace, file, out, ...steps] = process.argv.slice(2);
const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

async function press(page, keys) {
  const parts = keys.split("+");
  const key = parts.pop();
  for (const modifier of parts) await page.keyboard.down(modifier);
  await page.keyboard.press(key);
  for (const modifier of parts.reverse()) await page.keyboard.up(modifier);
}

/** Clicks the Variables view's row of `label` (its text starts with `label:` or `label `). */
async function expand(page, label) {
  const rows = await page.$$(".debug-view-content .monaco-list-row, .pane-body .monaco-list-row");
  for (const row of rows) {
    const text = (await row.evaluate((element) => element.textContent || "")).trim();
    if (text.startsWith(`${label}:`) || text.startsWith(`${label} `)) {
      await row.click();
      return true;
    }
  }
  return false;
}

async function palette(page, title) {
  await page.keyboard.press("F1");
  await page.waitForSelector(".quick-input-widget input", { visible: true });
  await page.keyboard.type(title, { delay: 20 });
  await sleep(1500);
  await page.keyboard.press("Enter");
}

(async () => {
  const browser = await puppeteer.launch({
    executablePath: "/usr/bin/chromium",
    headless: true,
    args: ["--no-sandbox", "--disable-gpu", "--window-size=1600,1000"],
    defaultViewport: { width: 1600, height: 1000 },
  });
  const page = await browser.newPage();
  page.on("pageerror", (error) => console.error(`[page] ${error}`));
  await page.goto(`http://127.0.0.1:${port}/?folder=${encodeURIComponent(workspace)}`, { waitUntil: "domcontentloaded" });
  await page.waitForSelector(".monaco-workbench", { timeout: 60000 });
  await sleep(5000);
  await page.click(".monaco-workbench .part.editor");
  await press(page, "Control+p");
  await page.waitForSelector(".quick-input-widget input", { visible: true });
  await page.keyboard.type(file, { delay: 20 });
  await sleep(1500);
  await page.keyboard.press("Enter");
  await page.waitForSelector(".monaco-editor .view-lines", { timeout: 30000 });
  await sleep(8000); // the language server starts and publishes
  for (const step of steps) {
    const [kind, ...rest] = step.split(":");
    const value = rest.join(":");
    if (kind === "command") await palette(page, value);
    else if (kind === "wait") await sleep(Number(value));
    else if (kind === "key") await press(page, value);
    else if (kind === "goto") {
      await press(page, "Control+g");
      await page.waitForSelector(".quick-input-widget input", { visible: true });
      await page.keyboard.type(value, { delay: 20 });
      await page.keyboard.press("Enter");
    } else if (kind === "expand") {
      if (!(await expand(page, value))) {
        await page.screenshot({ path: out });
        throw new Error(`no row \`${value}\` in the Variables view (what there is: ${out})`);
      }
    } else throw new Error(`unknown step ${step}`);
    await sleep(1000);
  }
  await page.screenshot({ path: out });
  await browser.close();
})().catch((error) => {
  console.error(error);
  process.exit(1);
});
