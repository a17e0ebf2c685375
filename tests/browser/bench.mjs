// The page measured, printed and never asserted beyond sanity: a 32 × 32 gain sweep on the
// pool of workers, and the worker's speed "as fast as possible" on two runs. Not part of the
// test command (a measurement is not a test): `npm run bench` after `trunk build --release`;
// docs/PERFORMANCE.md has the figures.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { openPage, consoleErrors, page, status, sleep, until, click, typeInto } from './support.mjs';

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
    console.log(`worker speed, ${what} (${name}), as fast as possible: ${s.status.achieved.toFixed(0)}× real time, ` +
      `${s.status.samples_per_second.toFixed(0)} samples/s (headless Chromium, software rendering)`);
    assert.ok(s.status.achieved > 0);
    await click('speed_1×');
  });
}
