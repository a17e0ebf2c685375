// The simulator page in Debian's Chromium, driven with real key presses and clicks.
// Serves the Trunk build in ../../dist on a loopback port. The egui canvas has no DOM:
// the page's read-only window.rmsStatus() returns the latest status, telemetry and the
// screen rectangles of the main controls as JSON.
//
// Run: (cd tests/browser && npm test) after `trunk build --release`; it runs this file, then
// training.test.mjs (the layouts, the cautions, the tasks), each with its own server and
// Chromium (side by side on 2 cores they took as long and timed out: the page is CPU-bound). The page's measurements (a large sweep, the worker's speed) are in
// bench.mjs: `npm run bench`.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { PNG } from 'pngjs';
import { openPage, browser, page, url, consoleErrors, artifacts, status, sleep, until, click, typeInto, usePage, setGamepad } from './support.mjs';

const RELIABILITY_WALL_S = Number(process.env.RMS_RELIABILITY_S ?? 20);

openPage();

test('the page loads, the simulation runs, no console error', async () => {
  const s1 = await until('the simulation to start', (s) => s.status && s.status.t > 0.5);
  await sleep(1500);
  const s2 = await status();
  assert.ok(s2.status.t > s1.status.t + 0.3, `sim time advances: ${s1.status.t} -> ${s2.status.t}`);
  assert.equal(s2.status.stopped, null);
  assert.equal(await page.locator('#loading').count(), 0, 'the loading message is gone');
  assert.deepEqual(consoleErrors, []);
});

test('holding the ẋ key moves the arm in x; releasing returns the command to zero', async () => {
  // Focus the canvas on the plots, away from the controls.
  await page.mouse.click(1000, 600);
  await page.keyboard.down('d');
  const held = await until('the ẋ command', (s) => s.status.command.rates[1] > 0, 10000);
  assert.equal(held.status.command.mode, 'cartesian');
  await sleep(3000);
  const moving = await status();
  await page.keyboard.up('d');
  assert.ok(moving.telemetry.pose_rate[1] > 1e-4, `measured ẋ ${moving.telemetry.pose_rate[1]} m/s`);
  const released = await until('the command back to zero', (s) => s.status.command.rates.every((r) => r === 0), 10000);
  assert.deepEqual(released.status.command.rates, [0, 0, 0]);
});

test('a gamepad stick deflection commands its share of the rate limit; releasing returns to zero', async () => {
  const before = await status();
  const limit = before.status.limits.x_dot;
  // Left stick right: ẋ at 60 % of the limit.
  await setGamepad([0.6, 0, 0, 0]);
  const held = await until('the ẋ command from the stick', (s) => s.status.command.rates[1] > 0, 10000);
  assert.ok(Math.abs(held.status.command.rates[1] - 0.6 * limit) < 1e-9,
    `ẋ ${held.status.command.rates[1]} m/s for 0.6 of ${limit} m/s`);
  assert.equal(held.status.command.rates[0], 0);
  assert.equal(held.status.command.rates[2], 0);
  // Right stick left (axis 2 at -0.5): +θ̇ at half its limit.
  await setGamepad([0, 0, -0.5, 0]);
  const turning = await until('the θ̇ command from the right stick', (s) => s.status.command.rates[0] > 0, 10000);
  assert.ok(Math.abs(turning.status.command.rates[0] - 0.5 * before.status.limits.theta_dot) < 1e-9,
    `θ̇ ${turning.status.command.rates[0]} rad/s`);
  // Inside the dead zone the stick commands nothing.
  await setGamepad([0.1, -0.1, 0.1, 0]);
  await until('the command back to zero in the dead zone', (s) => s.status.command.rates.every((r) => r === 0), 10000);
  await setGamepad([0, -0.8, 0, 0]);
  await until('ẏ from the left stick pushed up', (s) => Math.abs(s.status.command.rates[2] - 0.8 * limit) < 1e-9, 10000);
  // Disconnected: back to zero.
  await setGamepad(null);
  const released = await until('the command back to zero', (s) => s.status.command.rates.every((r) => r === 0), 10000);
  assert.deepEqual(released.status.command.rates, [0, 0, 0]);
  assert.deepEqual(consoleErrors, []);
});

test('switching the payload changes the rate limits shown', async () => {
  const before = await status();
  assert.equal(before.status.settings.payload, true);
  assert.equal(before.status.limits.x_dot, 0.03048);
  await click('payload');
  const after = await until('the unloaded limits', (s) => s.status.settings.payload === false, 10000);
  assert.equal(after.status.limits.x_dot, 0.36576);
  assert.equal(after.status.limits.theta_dot, 0.04);
  await click('payload');
  await until('the loaded limits again', (s) => s.status.limits.x_dot === 0.03048, 10000);
});

test('a changed setting re-runs the case before and after it in the page (what-if)', async () => {
  const before = await status();
  const on = before.status.settings.torque_limit;
  await click('torque_limit');
  // The what-if of this change (the payload test's toggles left one of their own).
  const s = await until('the what-if done', (s) => s.whatif && s.whatif.done && s.whatif.change.includes('torque limit'), 60000);
  assert.ok(s.whatif.change.includes('torque limit'), s.whatif.change);
  assert.equal(s.whatif.progress, 1);
  assert.equal(s.modified, true, 'the run says it was changed');
  await click('torque_limit');
  await until('the torque limit as before', (s) => s.status.settings.torque_limit === on, 10000);
  assert.deepEqual(consoleErrors, []);
});

test('the governor slows a saturating command: fig23 governed, its scale σ drawn with the torque', async () => {
  await click('scenario');
  await click('scenario_fig23');
  await until('fig23 loaded', (s) => s.status.scenario === 'fig23', 10000);
  await click('governor');
  const s = await until('the governor holding the command back',
    (s) => s.status.settings.governor === 'on' && s.telemetry && s.telemetry.governor_scale < 0.9, 20000);
  assert.ok(s.telemetry.governor_scale >= 0, JSON.stringify(s.telemetry.governor_scale));
  // The commanded ẏ is the governed one: below the scenario's 0.03048 m/s.
  assert.ok(s.telemetry.pose_rate_ref[2] < 0.03048, JSON.stringify(s.telemetry.pose_rate_ref));
  await page.screenshot({ path: path.join(artifacts, 'governor.png') });
  await click('governor');
  await until('the governor off, the command passed whole',
    (s) => s.status.settings.governor === 'off' && s.telemetry.governor_scale === 1, 10000);
  assert.deepEqual(consoleErrors, []);
});

test('observed link states: the modified controller on the observer, its error plotted', async () => {
  await click('scenario');
  await click('scenario_fig14');
  await until('fig14 loaded', (s) => s.status.scenario === 'fig14', 10000);
  await click('link_states');
  const s = await until('the controller on estimates off the links',
    (s) => s.status.settings.link_states === 'observed' && s.telemetry &&
      s.telemetry.ql_est.some((q, j) => q !== s.telemetry.ql[j]), 20000);
  // Within the ambiguity the motor measurements leave inside the backlash band (3.2e-4 rad).
  const error = Math.max(...s.telemetry.ql_est.map((q, j) => Math.abs(q - s.telemetry.ql[j])));
  assert.ok(error < 3.2e-4, `estimate error ${error}`);
  await until('the error plotted', (s) => s.rects && s.rects.plot_estimate, 10000);
  // The change's what-if re-runs the case on observed link states (a snapshot of a run on
  // measured ones starts its observer at the links).
  const w = await until('the observer what-if done',
    (s) => s.whatif && s.whatif.done && s.whatif.change.includes('link states'), 60000);
  assert.ok(!w.errors.some((e) => e.includes('what-if')), JSON.stringify(w.errors));
  await page.screenshot({ path: path.join(artifacts, 'observer.png') });
  await click('link_states');
  await until('measured again', (s) => s.status.settings.link_states === 'measured' &&
    s.telemetry.ql_est.every((q, j) => q === s.telemetry.ql[j]), 10000);
  assert.deepEqual(consoleErrors, []);
});

test('the Analysis tab linearizes the run at its state: poles, Bode, margins; an edited gain moves the poles', async () => {
  await click('scenario');
  await click('scenario_fig13');
  await until('fig13 running', (s) => s.status.scenario === 'fig13' && s.status.t > 1, 20000);
  await click('tab_analysis');
  const poles = (s) => s.analysis && s.analysis.current && s.analysis.current.result.Ok &&
    s.analysis.current.result.Ok.poles;
  const s = await until('the model at the run\'s state', (s) => poles(s), 30000);
  const ok = s.analysis.current.result.Ok;
  assert.ok(s.analysis.t > 1, `the point: ${s.analysis.t}`);
  assert.equal(ok.margins.length, 3);
  assert.ok(ok.bode.length > 100 && ok.poles.length > 10);
  assert.deepEqual(ok.passivity.map((p) => p.port), ['torque', 'voltage', 'sampled']);
  for (const probe of ['plot_poles', 'plot_bode', 'analysis_table', 'plot_energy']) {
    assert.ok(s.rects[probe], `${probe} drawn`);
  }
  await page.screenshot({ path: path.join(artifacts, 'analysis.png') });
  // K_pℓ typed as 8: the same point, other poles.
  const before = JSON.stringify(ok.poles);
  await typeInto('gain_kp_link', '8');
  const moved = await until('the poles moved',
    (s) => s.status.settings.gains.kp_link === 8 && poles(s) && JSON.stringify(poles(s)) !== before, 30000);
  assert.equal(moved.analysis.t, s.analysis.t, 'at the same point');
  await click('tab_plots');
  assert.deepEqual(consoleErrors, []);
});

test('choosing scenario fig13 from the menu runs it', async () => {
  await click('scenario');
  await click('scenario_fig21');
  await until('fig21 loaded', (s) => s.status.scenario === 'fig21', 10000);
  await click('scenario');
  await click('scenario_fig13');
  const s = await until('fig13 loaded and running', (s) => s.status.scenario === 'fig13' && s.status.t > 1.0, 20000);
  assert.equal(s.status.settings.controller, 'modified');
  assert.equal(s.status.settings.gains.kp_motor, 4);
  assert.equal(s.status.settings.torque_limit, false);
  // Its own command runs: the θ̇ step.
  assert.ok(s.status.command.rates[0] > 0, `fig13 commands θ̇: ${JSON.stringify(s.status.command)}`);
  await page.screenshot({ path: path.join(artifacts, 'page.png') });
  // The screenshot is not blank: the page drew something besides the background.
  assert.ok(fs.statSync(path.join(artifacts, 'page.png')).size > 30000);
});

test('the wgpu arm view draws the links and the payload where the telemetry puts them', async () => {
  const s = await until('the arm view drawn', (s) => s.rects && s.rects.arm_view && s.rects.arm_link2 && s.rects.arm_payload);
  const shot = await page.screenshot({ path: path.join(artifacts, 'arm-view.png') });
  const png = PNG.sync.read(shot);
  const dpr = await page.evaluate(() => window.devicePixelRatio);
  const pixel = ([x, y]) => {
    const i = (Math.floor(y * dpr) * png.width + Math.floor(x * dpr)) * 4;
    return [png.data[i], png.data[i + 1], png.data[i + 2]];
  };
  const off = (a, b) => Math.max(...a.map((v, k) => Math.abs(v - b[k])));
  // The view's colours (crates/rms-app/src/arm_view/scene.rs), within what WebGL2 in
  // software and the page's compositing change.
  const LINK = [90, 160, 240], PAYLOAD = [205, 160, 95], BACKGROUND = [20, 22, 26];
  for (const name of ['arm_link1', 'arm_link2', 'arm_link3']) {
    const c = pixel(s.rects[name]);
    assert.ok(off(c, LINK) <= 24, `${name} at ${s.rects[name]} has the link colour: ${c}`);
  }
  const p = pixel(s.rects.arm_payload);
  assert.ok(off(p, PAYLOAD) <= 24, `the payload at ${s.rects.arm_payload} has its colour: ${p}`);
  // Where the arm is, the view is not background; its corner, away from the arm, is dark.
  const [x, y, w, h] = s.rects.arm_view;
  assert.ok(off(pixel(s.rects.arm_joint2), BACKGROUND) > 60, 'the elbow is drawn');
  const corner = pixel([x + w - 3, y + h - 3]);
  assert.ok(Math.max(...corner) < 90, `the view's corner is background or grid: ${corner}`);
});

test('the arm view zooms with the wheel, pans by dragging and fits on a double-click', async () => {
  const ready = (s) => s.rects && s.rects.arm_view && s.rects.arm_joint1 && s.rects.arm_joint2;
  const span = (s) => Math.hypot(s.rects.arm_joint2[0] - s.rects.arm_joint1[0], s.rects.arm_joint2[1] - s.rects.arm_joint1[1]);
  const s0 = await until('the arm view', ready);
  const [x, y, w, h] = s0.rects.arm_view;
  const [cx, cy] = [x + w / 2, y + h / 2];
  await page.mouse.move(cx, cy);
  await page.mouse.wheel(0, -300);
  const s1 = await until('zoomed in', (s) => ready(s) && span(s) > 1.5 * span(s0), 20000);
  // egui spreads a wheel's scroll over frames: on a slow machine the zoom was still easing
  // in a second later (268.3 → 270.7 px across the pan). Pan once the scale holds still.
  let last = span(s1);
  const s2 = await until('the zoom settled', (s) => {
    if (!ready(s)) return false;
    const still = Math.abs(span(s) - last) < 0.05;
    last = span(s);
    return still;
  }, 20000);
  await page.mouse.move(cx, cy);
  await page.mouse.down();
  await page.mouse.move(cx + 40, cy + 25, { steps: 8 });
  await page.mouse.up();
  const moved = (s) => [s.rects.arm_joint1[0] - s2.rects.arm_joint1[0], s.rects.arm_joint1[1] - s2.rects.arm_joint1[1]];
  const s3 = await until('panned with the pointer', (s) => ready(s) && Math.abs(moved(s)[0] - 40) < 4 && Math.abs(moved(s)[1] - 25) < 4, 20000);
  assert.ok(Math.abs(span(s3) - span(s2)) < 2, `a pan keeps the scale: ${span(s2)} -> ${span(s3)}`);
  await page.mouse.dblclick(cx, cy);
  await until('fitted again', (s) => ready(s) && Math.abs(span(s) - span(s0)) < 2 &&
    Math.abs(s.rects.arm_joint1[0] - s0.rects.arm_joint1[0]) < 3, 20000);
  assert.ok(span(s1) > span(s0));
});

test('export the run as CSV and as a replay, load the replay back', async () => {
  const [csv] = await Promise.all([page.waitForEvent('download'), click('export_csv')]);
  const csvPath = path.join(artifacts, 'run.csv');
  await csv.saveAs(csvPath);
  const lines = fs.readFileSync(csvPath, 'utf8').trim().split('\n');
  assert.ok(lines[0].startsWith('t,theta,x,y,theta_dot,x_dot,y_dot,theta_ref,x_ref,y_ref,ql1,ql2,ql3'));
  assert.ok(lines.length > 100, `${lines.length} rows`);
  const [replay] = await Promise.all([page.waitForEvent('download'), click('export_replay')]);
  const replayPath = path.join(artifacts, 'replay.json');
  await replay.saveAs(replayPath);
  const recorded = JSON.parse(fs.readFileSync(replayPath, 'utf8'));
  assert.equal(recorded.format, 'rms-replay-3');
  const [chooser] = await Promise.all([page.waitForEvent('filechooser'), click('load_replay')]);
  await chooser.setFiles(replayPath);
  const s = await until('the replay running from its start', (s) => s.status.scenario === recorded.scenario && s.status.t < 2.0, 20000);
  assert.equal(s.status.stopped, null);
});

// The worker killed mid-run, silently (terminate: no error event, only the heartbeat
// tells) and by a panic (a trapped WebAssembly instance): the page says so, starts a new
// worker, restores the run from its last checkpoint and the log of acknowledged commands,
// and goes on. Every sample shown before and after equals the same sample of the run's
// CSV (regenerated by replaying the recording: the uninterrupted run with the same input),
// and the key pressed while the worker was dead is in the recording.
const COLUMNS = { t: (s) => s.t, theta: (s) => s.pose[0], x: (s) => s.pose[1], y: (s) => s.pose[2],
  x_dot: (s) => s.pose_rate[1], ql1: (s) => s.ql[0], ql2: (s) => s.ql[1], ql3: (s) => s.ql[2],
  qm1: (s) => s.qm[0], qmd2: (s) => s.qmd[1], tau3: (s) => s.tau[2], energy: (s) => s.energy };

for (const how of ['terminate', 'panic']) {
  test(`the run survives its worker dying (${how}) and goes on with the same telemetry`, async () => {
    await click('scenario');
    await click('scenario_fig13');
    await until('fig13 from its start', (s) => s.status.scenario === 'fig13' && s.status.t < 2 && s.status.running, 20000);
    await click('speed_2×');
    const seen = [];
    const watch = async (ms) => {
      const t0 = Date.now();
      while (Date.now() - t0 < ms) {
        const s = await status();
        if (s.telemetry && s.status.scenario === 'fig13') seen.push(s.telemetry);
        await sleep(150);
      }
    };
    await page.mouse.click(1000, 600);
    await watch(1500);
    await page.keyboard.down('d');
    await watch(800);
    await page.keyboard.up('d');
    await watch(300);
    const before = await status();
    assert.equal(await page.evaluate((how) => window.rmsCrashWorker(how), how), 'ok');
    // Pressed while the worker is dead (or dying): it must reach the new one.
    await page.keyboard.down('a');
    await sleep(300);
    await page.keyboard.up('a');
    const recovered = await until('a new worker took the run over',
      (s) => s.recoveries.length === before.recoveries.length + 1, 30000);
    const r = recovered.recoveries.at(-1);
    console.log(`recovery (${how}): ${r.reason}; checkpoint at t = ${r.checkpoint_t} s, ` +
      `${r.replayed} logged command(s) applied again, ${r.resent} re-sent`);
    assert.ok(how === 'terminate' ? r.reason.includes('did not answer') : r.reason.includes('panicked'), r.reason);
    await watch(3000);
    const after = await status();
    assert.ok(after.status.t > before.status.t + 2, `the run went on: ${before.status.t} -> ${after.status.t} s`);
    assert.equal(after.status.stopped, null);
    await click('run_pause');
    await until('paused', (s) => !s.status.running, 10000);
    const [csv] = await Promise.all([page.waitForEvent('download'), click('export_csv')]);
    const csvPath = path.join(artifacts, `recovered-${how}.csv`);
    await csv.saveAs(csvPath);
    const [header, ...lines] = fs.readFileSync(csvPath, 'utf8').trim().split('\n');
    const names = header.split(',');
    const rows = new Map(lines.map((l) => { const v = l.split(',').map(Number); return [v[0], v]; }));
    const shown = seen.filter((s) => s.t > 0);
    assert.ok(shown.some((s) => s.t < before.status.t) && shown.some((s) => s.t > before.status.t + 1),
      'samples from before and after the crash');
    for (const s of shown) {
      const row = rows.get(s.t);
      assert.ok(row, `the run's CSV has the sample at t = ${s.t}`);
      for (const [name, get] of Object.entries(COLUMNS)) {
        assert.equal(row[names.indexOf(name)], get(s), `${name} at t = ${s.t}`);
      }
    }
    const [replay] = await Promise.all([page.waitForEvent('download'), click('export_replay')]);
    const replayPath = path.join(artifacts, `recovered-${how}.json`);
    await replay.saveAs(replayPath);
    const events = JSON.parse(fs.readFileSync(replayPath, 'utf8')).events
      .filter((e) => e.action.kind === 'operator' && e.action.command.rates[1] < 0);
    assert.ok(events.length >= 1, 'the key pressed while the worker was dead is in the recording');
    await click('run_pause');
    await click('speed_1×');
    assert.deepEqual(consoleErrors, []);
  });
}



test('a gain sweep runs in the page on a pool of workers; a click on a cell loads its gains', async () => {
  await click('tab_sweep');
  await typeInto('sweep_x_n', 4);
  await typeInto('sweep_y_n', 3);
  await click('sweep_run');
  const s = await until('the sweep done', (s) => s.sweep && s.sweep.over, 120000);
  assert.equal(s.sweep.total, 12, 'a 4 × 3 grid');
  assert.equal(s.sweep.done, 12);
  assert.ok(s.sweep.workers >= 2, `a pool of ${s.sweep.workers} workers`);
  assert.deepEqual(s.sweep.errors, []);
  assert.equal(s.sweep.x, 'kp_motor');
  // The top right cell: kp_motor and kp_link at the top of their ranges (8 and 10).
  const [x, y, w, h] = s.rects.sweep_map;
  await page.mouse.click(x + w * (3.5 / 4), y + h * (0.5 / 3));
  const loaded = await until("the cell's gains running",
    (s) => s.status.settings.gains.kp_motor === 8 && s.status.settings.gains.kp_link === 10, 20000);
  assert.equal(loaded.status.scenario, 'fig13');
  // The tuner, from Gain 2 on fig13, in a worker of its own; its path goes on the map.
  await click('tune_run');
  const tuned = await until('the tuning done', (s) => s.tune && s.tune.over, 120000);
  assert.equal(tuned.tune.error, null);
  assert.ok(tuned.tune.evaluations > 5 && tuned.tune.best_cost <= tuned.tune.start_cost,
    `cost ${tuned.tune.start_cost} -> ${tuned.tune.best_cost} in ${tuned.tune.evaluations} evaluations`);
  console.log(`page tune: 40 iterations from Gain 2 on fig13, ${tuned.tune.evaluations} evaluations in ` +
    `${tuned.tune.seconds.toFixed(1)} s, cost ${tuned.tune.start_cost.toFixed(3)} -> ${tuned.tune.best_cost.toFixed(3)}`);
  await click('tune_load');
  const g = tuned.tune.best;
  await until('the tuned gains running', (s) => s.status.settings.gains.kp_link === g.kp_link &&
    s.status.settings.gains.kv_motor === g.kv_motor, 20000);
  await page.screenshot({ path: path.join(artifacts, 'sweep.png') });
  await click('tab_plots');
  assert.deepEqual(consoleErrors, []);
});


test(`reliability: random operator input at 10× for ${RELIABILITY_WALL_S} s of wall time`, async () => {
  // The unloaded arm, whose light links answer the stick fastest, with its scenario's gains.
  await page.goto(`${url}?scenario=fig34`);
  await until('fig34 running', (s) => s.status && s.status.scenario === 'fig34' && s.status.t > 0.5, 60000);
  await page.mouse.click(1000, 600);
  await click('speed_10×');
  const keys = ['q', 'e', 'a', 'd', 'w', 's'];
  const t0 = Date.now();
  let heapEarly = null;
  let seed = 12345;
  const random = () => ((seed = (seed * 1103515245 + 12345) % 2147483648) / 2147483648);
  while (Date.now() - t0 < RELIABILITY_WALL_S * 1000) {
    const key = keys[Math.floor(random() * keys.length)];
    await page.keyboard.down(key);
    await sleep(200 + random() * 800);
    await page.keyboard.up(key);
    await sleep(random() * 500);
    if (heapEarly === null && Date.now() - t0 > 10000) {
      heapEarly = await page.evaluate(() => performance.memory?.usedJSHeapSize ?? 0);
    }
  }
  const s = await status();
  const heapLate = await page.evaluate(() => performance.memory?.usedJSHeapSize ?? 0);
  console.log(`reliability: ${s.status.t.toFixed(1)} s simulated, history ${s.history} samples, ` +
    `JS heap ${(heapEarly / 1e6).toFixed(1)} -> ${(heapLate / 1e6).toFixed(1)} MB`);
  assert.equal(s.status.stopped, null, 'no divergence');
  assert.ok(s.history <= 68572, 'plot history is a bounded ring');
  assert.ok(heapLate - heapEarly < 64e6, 'memory stays bounded');
  assert.deepEqual(consoleErrors, []);
  await page.screenshot({ path: path.join(artifacts, 'after-reliability.png') });
});

// What a trainee's browser loads, and how soon the page draws (printed for the README,
// not asserted beyond sanity): every file's size as served (uncompressed here) and
// gzipped (as a server that compresses sends it), and the time from navigation to the
// first frame that laid out the controls.
test('the page load: transferred size and time to the first drawn frame (measured, printed)', async () => {
  const zlib = await import('node:zlib');
  const files = [];
  const listener = async (response) => {
    try {
      const body = await response.body();
      files.push({ url: response.url(), raw: body.length, gzip: zlib.gzipSync(body, { level: 9 }).length });
    } catch { /* a response without a body */ }
  };
  page.on('response', listener);
  const t0 = Date.now();
  await page.goto(url);
  await until('the first frame drawn', (s) => s.rects && s.rects.scenario, 60000);
  const firstFrame = (Date.now() - t0) / 1000;
  await sleep(2000);
  page.off('response', listener);
  const raw = files.reduce((a, f) => a + f.raw, 0);
  const gz = files.reduce((a, f) => a + f.gzip, 0);
  const app = files.find((f) => /rms-app-.*_bg\.wasm$/.test(f.url));
  console.log(`page load: ${files.length} files, ${(raw / 1e6).toFixed(2)} MB as served, ${(gz / 1e6).toFixed(2)} MB gzipped ` +
    `(the app's wasm ${(app.raw / 1e6).toFixed(2)} MB, ${(app.gzip / 1e6).toFixed(2)} MB gzipped); first frame drawn ` +
    `${firstFrame.toFixed(1)} s after navigation (loopback, headless Chromium, software rendering)`);
  assert.ok(app.raw < 9e6, `the app's wasm is size-optimized: ${app.raw} bytes`);
  assert.deepEqual(consoleErrors, []);
});

test('the first visit opens the tour; skipped, it stays closed on the next visit', async () => {
  const context = await browser.newContext({ viewport: { width: 1400, height: 900 } });
  const main = usePage(await context.newPage());
  page.on('console', (m) => { if (m.type() === 'error') consoleErrors.push(m.text()); });
  try {
    await page.goto(url);
    await until('the tour open', (s) => s.tour && s.rects.tour_skip, 60000);
    await click('tour_next');
    await until('its second page', (s) => s.tour && s.rects.tour_next, 10000);
    await click('tour_skip');
    await until('the tour closed', (s) => s.tour === false, 10000);
    await page.reload();
    const s = await until('the page again', (s) => s.status && s.status.t > 0.5, 60000);
    assert.equal(s.tour, false, 'remembered in local storage');
    await click('help');
    await until('Help replays it', (s) => s.tour, 10000);
    assert.deepEqual(consoleErrors, []);
  } finally {
    usePage(main);
    await context.close();
  }
});

test('a crash of the page itself is shown in a banner that says why, and the banner can be dismissed', async () => {
  // A page of its own (the main page's context belongs to it alone: `browser.newPage`).
  const main = usePage(await browser.newPage({ viewport: { width: 1400, height: 900 } }));
  await page.addInitScript(() => localStorage.setItem('rms-tour-done', '1'));
  const errors = [];
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  try {
    await page.goto(url);
    await until('the page running', (s) => s.status && s.status.t > 0.5, 60000);
    assert.equal(await page.evaluate(() => window.rmsCrashPage()), 'ok');
    const banner = page.locator('#error');
    await banner.waitFor({ state: 'visible', timeout: 10000 });
    const text = await banner.innerText();
    assert.ok(text.includes('The simulator crashed') && text.includes('a crash of the page for a test'), text);
    assert.ok(errors.some((e) => e.includes('The simulator crashed')), errors.join('\n'));
    await page.screenshot({ path: path.join(artifacts, 'crash-banner.png') });
    await banner.getByRole('button', { name: 'Dismiss' }).click();
    await banner.waitFor({ state: 'hidden', timeout: 5000 });
  } finally {
    await page.close();
    usePage(main);
  }
});
