// The example page (examples/web/index.html) in Debian's headless Chromium, served from the
// repository's root on loopback: it imports the package by name through its import map,
// runs fig13 in WebAssembly and plots it. Its sample count and final orientation are the
// Node entry's, to the last digit (the shortest text of the same bits).

import assert from "node:assert/strict";
import { after, before, test } from "node:test";
import { createReadStream, existsSync, mkdirSync, statSync } from "node:fs";
import http from "node:http";
import { createRequire } from "node:module";
import { extname, join, sep } from "node:path";
import { assertBuilt, loadPackage, root } from "./support.mjs";

const browserTests = join(root, "tests/browser/package.json");
assert.ok(existsSync(join(root, "tests/browser/node_modules/playwright-core")), "run scripts/setup-browser.sh first (playwright-core)");
const { chromium } = createRequire(browserTests)("playwright-core");

const types = { ".html": "text/html", ".js": "text/javascript", ".wasm": "application/wasm", ".json": "application/json" };
let server, browser, base;

before(async () => {
  assertBuilt();
  server = http.createServer((req, res) => {
    const file = join(root, decodeURIComponent(new URL(req.url, "http://x").pathname));
    if (!file.startsWith(root + sep) || !existsSync(file) || !statSync(file).isFile()) {
      res.writeHead(404);
      res.end();
      return;
    }
    res.writeHead(200, { "content-type": types[extname(file)] ?? "application/octet-stream" });
    createReadStream(file).pipe(res);
  });
  await new Promise((ok) => server.listen(0, "127.0.0.1", ok));
  base = `http://127.0.0.1:${server.address().port}`;
  browser = await chromium.launch({
    executablePath: "/usr/bin/chromium",
    args: ["--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update", "--no-first-run"],
  });
});

after(async () => {
  await browser?.close();
  server?.close();
});

test("the example page runs fig13 and plots it, with the Node entry's numbers", async () => {
  const page = await browser.newPage({ viewport: { width: 1000, height: 700 } });
  const errors = [];
  page.on("console", (m) => m.type() === "error" && errors.push(m.text()));
  page.on("pageerror", (e) => errors.push(String(e)));
  await page.goto(`${base}/examples/web/index.html`);
  await page.waitForSelector("body[data-state]", { timeout: 120_000 });
  const summary = await page.textContent("#summary");
  assert.equal(await page.getAttribute("body", "data-state"), "done", summary);
  assert.deepEqual(errors, []);

  const { Simulation, scenario } = await loadPackage();
  const run = new Simulation(scenario("fig13")).run();
  assert.match(summary, new RegExp(`^${run.t.length} samples to t = ${run.t.at(-1).toFixed(3)} s in \\d+ ms; `));
  assert.ok(summary.endsWith(`final orientation ${run.theta.at(-1)} rad`), summary);

  mkdirSync(join(root, "target/browser"), { recursive: true });
  await page.screenshot({ path: join(root, "target/browser/example-web.png") });
  // Every trace is drawn: pixels of each line's colour on the canvas.
  const counts = await page.evaluate(() => {
    const plots = { rate: { commanded: [0x11, 0x11, 0x11], theta: [0x1f, 0x6f, 0xd1] }, joint: { link: [0x2a, 0x9d, 0x4b], motor: [0xd1, 0x53, 0x1f] } };
    const out = {};
    for (const [id, colours] of Object.entries(plots)) {
      const canvas = document.getElementById(id);
      // Inside the plot area only (the page's margins: 56 px left, 12 right, 14 top, 30 bottom),
      // where no tick label is.
      const [x0, y0] = [60, 16];
      const { data } = canvas.getContext("2d").getImageData(x0, y0, canvas.width - 12 - x0, canvas.height - 30 - y0);
      for (const [name, [r, g, b]] of Object.entries(colours)) {
        out[name] = 0;
        for (let i = 0; i < data.length; i += 4) {
          if (Math.abs(data[i] - r) + Math.abs(data[i + 1] - g) + Math.abs(data[i + 2] - b) < 24) out[name] += 1;
        }
      }
    }
    return out;
  });
  for (const [name, n] of Object.entries(counts)) {
    assert.ok(n > 200, `the ${name} trace: ${n} pixels (${JSON.stringify(counts)})`);
  }
  await page.close();
});
