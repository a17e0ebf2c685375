// The page measured, printed and never asserted beyond sanity: a 32 × 32 gain sweep on the
// pool of workers, and the worker's speed "as fast as possible" on two runs, each beside the
// same measurement made natively by `rmsim bench` in this run (its release build, built here
// this checkout's, built first; before Chromium starts, whose page would take a core from it), as a ratio. Not part of the test command (a measurement is not a test):
// `npm run bench` after `trunk build --release`; docs/PERFORMANCE.md has the figures.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { openPage, consoleErrors, page, status, sleep, until, click, typeInto, root } from './support.mjs';

const rmsim = path.join(root, 'target', 'release', 'rmsim');

// This checkout's release build (a no-op where it is up to date).
execFileSync('cargo', ['build', '--release', '--bin', 'rmsim'], { cwd: root, stdio: 'inherit' });

/** The JSON lines `rmsim bench` prints for `args`, natively (the release build). */
function nativeBench(args) {
  const text = execFileSync(rmsim, ['bench', '--json', ...args], { cwd: root }).toString();
  return text.trim().split('\n').map((line) => JSON.parse(line));
}

/** The default (exponential) scheme's native speed (× real time, Simplified, one core) on
 * scenario `name`: the worker's scheme. */
function nativeSpeed(name) {
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'rms-bench-'));
  try {
    fs.copyFileSync(path.join(root, 'assets', 'scenarios', `${name}.json`), path.join(dir, `${name}.json`));
    const lines = nativeBench(['--all', '--scenarios', dir, '--repeat', '3']);
    return lines.find((l) => l.model === 'simplified').speed_x;
  } finally {
    fs.rmSync(dir, { recursive: true, force: true });
  }
}

// Natively first, with nothing else running: the page's sweep on one thread and on two, and
// the speeds of the two runs the worker flies.
const nativeSweep = nativeBench(['--sweep'])[0];
const native = { fig11: nativeSpeed('fig11'), fig34: nativeSpeed('fig34') };

openPage();

test('a 32 × 32 sweep of fig13 in the page (measured, printed, not asserted)', async () => {
  await click('scenario');
  await click('scenario_fig13');
  await until('fig13 loaded', (s) => s.status.scenario === 'fig13', 10000);
  await click('tab_sweep');
  await typeInto('sweep_x_n', 32);
  await typeInto('sweep_y_n', 32);
  await click('sweep_run');
  const s = await until('the 32 × 32 sweep done', (s) => s.sweep && s.sweep.over && s.sweep.total === 1024, 300000);
  console.log(`page sweep: 32 × 32 cells of fig13 (1024 runs of 40 s) in ${s.sweep.seconds.toFixed(1)} s on ` +
    `${s.sweep.workers} pool workers, the live run going at 1× beside them (headless Chromium, 2 cores)`);
  assert.equal(s.sweep.done, 1024);
  assert.deepEqual(s.sweep.errors, []);
  await click('tab_plots');
  assert.deepEqual(consoleErrors, []);
  // The same 1024 runs natively, on one thread and on two (`rmsim bench --sweep`).
  console.log(`native sweep, the same cells: ${nativeSweep.one_thread_s.toFixed(1)} s on one thread, ` +
    `${nativeSweep.two_threads_s.toFixed(1)} s on two (${nativeSweep.scaling.toFixed(2)}× one); the page's ` +
    `${s.sweep.workers} pool workers at ${(nativeSweep.two_threads_s / s.sweep.seconds).toFixed(2)}× the ` +
    `two-thread native rate`);
  assert.ok(nativeSweep.scaling > 0);
});

// The worker's speed on the loaded θ̇ step and on the slowest unloaded run of `rmsim bench
// --all` (fig34): printed for the README's table, never asserted beyond > 0.
for (const [name, what, atFoot] of [['fig11', 'loaded θ̇ step', false], ['fig34', 'unloaded ẏ step', true]]) {
  test(`worker speed at "as fast as possible", ${name} (measured, printed, not asserted)`, async () => {
    await click('scenario');
    if (atFoot) {
      // The menu scrolls: the unloaded runs are at its foot, below what it shows at first.
      const top = (await until('the scenario menu open', (s) => s.rects && s.rects.scenario_fig11)).rects.scenario_fig11;
      await page.mouse.move(top[0] + top[2] / 2, top[1] + 3 * top[3]);
      await page.mouse.wheel(0, 5000);
      await sleep(1000);
    }
    await click(`scenario_${name}`);
    await until(`${name} loaded`, (s) => s.status.scenario === name, 10000);
    await click('speed_max');
    await sleep(4000);
    const s = await status();
    await click('speed_1×');
    console.log(`worker speed, ${what} (${name}), as fast as possible: ${s.status.achieved.toFixed(0)}× real time, ` +
      `${s.status.samples_per_second.toFixed(0)} samples/s (headless Chromium, software rendering); natively ` +
      `${native[name].toFixed(0)}× (rmsim bench before the page opened, one core, the same exponential scheme): ` +
      `the worker at ${(s.status.achieved / native[name]).toFixed(2)}× native`);
    assert.ok(s.status.achieved > 0);
  });
}
