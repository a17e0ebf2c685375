// What the page tests and the page measurements share: a loopback server of the Trunk build
// in ../../dist, Debian's Chromium, and helpers that read the page's window.rmsStatus() and
// click its controls by the rectangles it reports (the egui canvas has no DOM).

import { before, after } from 'node:test';
import assert from 'node:assert/strict';
import http from 'node:http';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

export const here = path.dirname(fileURLToPath(import.meta.url));
export const root = path.resolve(here, '../..');
export const dist = path.join(root, 'dist');
export const artifacts = path.join(root, 'target', 'browser');

const types = { '.html': 'text/html', '.js': 'text/javascript', '.wasm': 'application/wasm', '.css': 'text/css' };
let server;
/** The browser, its main page (1400 × 900), the page's URL, and the console errors seen on it. */
export let browser, page, url;
export const consoleErrors = [];

/** Registers the hooks that serve the build, open Chromium and load the page (once per file). */
export function openPage() {
before(async () => {
  assert.ok(fs.existsSync(path.join(dist, 'index.html')), 'build the page first: trunk build --release');
  fs.mkdirSync(artifacts, { recursive: true });
  server = http.createServer((req, res) => {
    const name = decodeURIComponent(new URL(req.url, 'http://x').pathname);
    const file = path.join(dist, name === '/' ? 'index.html' : name);
    if (!file.startsWith(dist) || !fs.existsSync(file)) { res.writeHead(404); res.end(); return; }
    res.writeHead(200, { 'content-type': types[path.extname(file)] ?? 'application/octet-stream' });
    fs.createReadStream(file).pipe(res);
  });
  await new Promise((ok) => server.listen(0, '127.0.0.1', ok));
  url = `http://127.0.0.1:${server.address().port}/`;
  browser = await chromium.launch({
    executablePath: '/usr/bin/chromium',
    args: ['--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-component-update',
      '--no-first-run', '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
  });
  page = await browser.newPage({ viewport: { width: 1400, height: 900 } });
  // The tour was seen (a test of its own checks the first visit's).
  await page.addInitScript(() => localStorage.setItem('rms-tour-done', '1'));
  page.on('console', (m) => { if (m.type() === 'error') consoleErrors.push(m.text()); });
  page.on('pageerror', (e) => consoleErrors.push(String(e)));
  await page.goto(url);
});

after(async () => {
  await browser?.close();
  server?.close();
});
}

/** Makes `p` the page the helpers (and importers' `page`) drive; returns the one before. */
export function usePage(p) {
  const before = page;
  page = p;
  return before;
}

export const status = async () => JSON.parse(await page.evaluate(() => (window.rmsStatus ? window.rmsStatus() : 'null')));
export const sleep = (ms) => new Promise((ok) => setTimeout(ok, ms));

export async function until(what, predicate, timeoutMs = 60000) {
  const t0 = Date.now();
  for (;;) {
    const s = await status();
    if (s && predicate(s)) return s;
    if (Date.now() - t0 > timeoutMs) {
      // The run's status, and what else the page knows that could explain it.
      const more = s && { recoveries: s.recoveries, errors: s.errors, link_error: s.link_error, hand: s.hand,
        sweep: s.sweep && { ...s.sweep, cells: undefined }, tune: s.tune && { over: s.tune.over, error: s.tune.error } };
      throw new Error(`timed out waiting for ${what}: ${JSON.stringify(s?.status ?? s)} ${JSON.stringify(more)}`);
    }
    await sleep(200);
  }
}

// Scrolls the panel a control is in until the control lies inside the viewport (the
// left panel scrolls inside itself where the window is short).
export async function scrollIntoView(name) {
  const vh = page.viewportSize().height;
  for (let i = 0; i < 20; i++) {
    const s = await until(`control ${name} laid out`, (s) => s.rects && s.rects[name]);
    const [x, y, w, h] = s.rects[name];
    if (y >= 0 && y + h <= vh) return;
    await page.mouse.move(Math.max(5, Math.min(x + w / 2, 250)), vh / 2);
    await page.mouse.wheel(0, y + h > vh ? 200 : -200);
    await sleep(150);
  }
}

// Clicks a control once its rectangle has stayed put over two readings (a popup is laid
// out in one frame and can move in the next).
export async function click(name) {
  await scrollIntoView(name);
  let last = null;
  const s = await until(`control ${name} on screen, settled`, (s) => {
    const r = s.rects && s.rects[name];
    const settled = r && last && r.every((v, k) => Math.abs(v - last[k]) < 0.5);
    last = r ?? null;
    return settled;
  });
  const [x, y, w, h] = s.rects[name];
  await page.mouse.click(x + w / 2, y + h / 2);
}


// Types a number into an egui DragValue: a click opens its text edit.
export async function typeInto(name, value) {
  await click(name);
  await sleep(400);
  await page.keyboard.press('Control+A');
  await page.keyboard.type(String(value));
  await page.keyboard.press('Enter');
  await sleep(400);
}

// A synthetic gamepad: an object on Gamepad.prototype with its own axes, returned by
// navigator.getGamepads (the app reads the attributes as properties).
export async function setGamepad(axes) {
  await page.evaluate((axes) => {
    const pad = Object.create(Gamepad.prototype, {
      connected: { value: true }, axes: { value: axes }, buttons: { value: [] },
      id: { value: 'synthetic pad' }, index: { value: 0 }, mapping: { value: 'standard' },
      timestamp: { value: performance.now() },
    });
    navigator.getGamepads = () => (axes ? [pad, null, null, null] : [null, null, null, null]);
  }, axes);
}
