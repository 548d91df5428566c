// The screenshot docs/book/src/images/vscode-debug-variables.png: a stop in the real VS Code (code-server from
// ../shared/tools/vscode-browser/, started by its start.sh) with a Lua table opened in the
// Variables view. As ../shared/tools/vscode-browser/debug.js does it (open FILE, F9 on LINE, F5
// with the workspace's .vscode/launch.json), then one click on the twistie of the variable NAME
// in the Variables view, which debug.js's keys cannot reach.
// usage: NODE_PATH=DIR/node_modules node docs/tools/debug-expand.js PORT WORKSPACE FILE LINE NAME OUT.png
const puppeteer = require("puppeteer-core");
const [port, workspace, file, line, name, out] = process.argv.slice(2);
const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

/** The Variables view's row of `label` (its text starts with `label:`), clicked to open it. */
async function expand(page, label) {
  const rows = await page.$$(".debug-view-content .monaco-list-row, .pane-body .monaco-list-row");
  for (const row of rows) {
    const text = await row.evaluate((element) => element.textContent || "");
    if (text.trim().startsWith(`${label}:`) || text.trim().startsWith(`${label} `)) {
      await row.click();
      return true;
    }
  }
  return false;
}

(async () => {
  const browser = await puppeteer.launch({
    executablePath: "/usr/bin/chromium",
    headless: true,
    args: ["--no-sandbox", "--disable-gpu", "--window-size=1600,1000"],
    defaultViewport: { width: 1600, height: 1000 },
  });
  const page = await browser.newPage();
  await page.goto(`http://127.0.0.1:${port}/?folder=${encodeURIComponent(workspace)}`, { waitUntil: "domcontentloaded" });
  await page.waitForSelector(".monaco-workbench", { timeout: 60000 });
  await sleep(5000);
  await page.click(".monaco-workbench .part.editor");
  await page.keyboard.down("Control");
  await page.keyboard.press("p");
  await page.keyboard.up("Control");
  await page.waitForSelector(".quick-input-widget input", { visible: true });
  await page.keyboard.type(file, { delay: 20 });
  await sleep(1500);
  await page.keyboard.press("Enter");
  await page.waitForSelector(".monaco-editor .view-lines", { timeout: 30000 });
  await sleep(8000);
  await page.keyboard.down("Control");
  await page.keyboard.press("g");
  await page.keyboard.up("Control");
  await sleep(800);
  await page.keyboard.type(String(line), { delay: 20 });
  await page.keyboard.press("Enter");
  await sleep(800);
  await page.keyboard.press("F9");
  await sleep(1000);
  await page.keyboard.press("F5");
  await sleep(10000);
  if (!(await expand(page, name))) {
    await page.screenshot({ path: out });
    throw new Error(`no row \`${name}\` in the Variables view (what there is: ${out})`);
  }
  await sleep(3000);
  await page.screenshot({ path: out });
  await browser.close();
})().catch((error) => {
  console.error(error);
  process.exit(1);
});
