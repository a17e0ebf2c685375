// The page at a laptop's and a desktop's screen size, its caution-and-warning strip, and a
// trainee's tasks flown to their debriefs, in Debian's Chromium: the other half of the page
// tests (page.test.mjs), run after it by `npm test`, with a server and a browser of its own.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import path from 'node:path';
import { PNG } from 'pngjs';
import { openPage, page, url, consoleErrors, artifacts, status, sleep, until, click, typeInto, setGamepad } from './support.mjs';

openPage();

// Training: a task opened by its link and flown with the keys to its debrief; a link with
// faults opens a run that has them; a bad link is named in the page and the run goes on.
// The rectangle [x, y, w, h] lies inside the viewport.
const inside = (r, vw, vh) => r && r[0] >= -0.5 && r[1] >= -0.5 && r[0] + r[2] <= vw + 0.5 && r[1] + r[3] <= vh + 0.5;
// The rectangle a lies within the rectangle b.
const within = (a, b) => a && b && a[0] >= b[0] - 0.5 && a[1] >= b[1] - 0.5 &&
  a[0] + a[2] <= b[0] + b[2] + 0.5 && a[1] + a[3] <= b[1] + b[3] + 0.5;
// Two rectangles overlap (by more than a pixel).
const overlap = (a, b) => Math.min(a[0] + a[2], b[0] + b[2]) - Math.max(a[0], b[0]) > 1 &&
  Math.min(a[1] + a[3], b[1] + b[3]) - Math.max(a[1], b[1]) > 1;

// Every panel inside the viewport and apart from the others; every plot's data area on
// screen and clear of its legend.
function checkLayout(s, vw, vh, also = []) {
  const names = ['panel_caution', 'panel_controls', 'readouts', 'panel_arm', 'plots', ...also];
  for (const n of names) assert.ok(inside(s.rects[n], vw, vh), `${n} inside ${vw}×${vh}: ${JSON.stringify(s.rects[n])}`);
  const apart = ['panel_caution', 'panel_controls', 'readouts', 'panel_arm', 'plots'];
  for (let i = 0; i < apart.length; i++) {
    for (let j = i + 1; j < apart.length; j++) {
      assert.ok(!overlap(s.rects[apart[i]], s.rects[apart[j]]), `${apart[i]} and ${apart[j]} apart at ${vw}×${vh}`);
    }
  }
  const plots = Object.keys(s.rects).filter((k) => k.startsWith('plot_'));
  assert.equal(plots.length, 9, plots.join());
  for (const p of plots) {
    const id = p.slice(5);
    assert.ok(inside(s.rects[p], vw, vh), `${p} on screen at ${vw}×${vh}: ${JSON.stringify(s.rects[p])}`);
    assert.ok(s.rects[p][3] >= 40, `${p} tall enough to read: ${s.rects[p][3]}`);
    assert.ok(!overlap(s.rects[`legend_${id}`], s.rects[p]), `legend_${id} clear of its data at ${vw}×${vh}`);
  }
}

test('at 1366×768 and 1920×1080, compared side by side with the RMS controller (both arms drawn, both runs reported) and a what-if, the panels fit and no legend covers data', async () => {
  await page.setViewportSize({ width: 1366, height: 768 });
  await page.goto(url);
  await until('fig13 running', (s) => s.status && s.status.scenario === 'fig13' && s.status.t > 0.5, 60000);
  await click('compare');
  await click('compare_rms');
  const c = await until('the second run going', (s) => s.status.twin && s.twin_telemetry && s.status.t > 3 &&
    s.rects.arm_twin_link2, 30000);
  assert.equal(c.status.twin.settings.controller, 'rms');
  assert.equal(c.status.settings.controller, 'modified');
  assert.equal(c.twin_telemetry.t, c.telemetry.t, 'the two runs step in lockstep');
  assert.notDeepEqual(c.twin_telemetry.ql, c.telemetry.ql);
  const shot = PNG.sync.read(await page.screenshot({ path: path.join(artifacts, 'compare.png') }));
  const dpr = await page.evaluate(() => window.devicePixelRatio);
  const [x, y] = c.rects.arm_twin_link2;
  const i = (Math.floor(y * dpr) * shot.width + Math.floor(x * dpr)) * 4;
  const px = [shot.data[i], shot.data[i + 1], shot.data[i + 2]];
  // B's centre lines are drawn over A: B shows even where the two arms coincide.
  const off = Math.max(...px.map((v, k) => Math.abs(v - [245, 125, 60][k])));
  assert.ok(off <= 40, `B's link 2 at ${x}, ${y} has B's colour: ${px}`);
  await click('torque_limit');
  await until('the what-if over the compared run', (s) => s.whatif && s.whatif.done && s.status.twin, 60000);
  // The same page at both sizes (a resize lays it out again).
  const views = [];
  for (const [vw, vh] of [[1366, 768], [1920, 1080]]) {
    await page.setViewportSize({ width: vw, height: vh });
    const s = await until(`laid out at ${vw}×${vh}`, (s) => s.rects.panel_arm &&
      Math.abs(s.rects.panel_arm[0] + s.rects.panel_arm[2] - vw) < 12 && s.rects.plot_rate0, 10000);
    await sleep(300);
    checkLayout(await status(), vw, vh, ['arm_view']);
    await page.screenshot({ path: path.join(artifacts, `layout-${vw}x${vh}.png`) });
    // The gain sweep's tab at the same size: its form, a small map with its colour bar and
    // its caption whole, within the tab's area.
    await click('tab_sweep');
    if (views.length === 0) {
      await typeInto('sweep_x_n', 3);
      await typeInto('sweep_y_n', 2);
      await click('sweep_run');
      // Its pool's Web Workers start beside the two compared runs and the what-if: slow on a
      // loaded 2-core machine (a fresh-clone run once took over 60 s here).
      await until('the small sweep done', (s) => s.sweep && s.sweep.over, 180000);
    }
    const w = await until('the sweep tab laid out', (s) => s.rects.sweep_figure && s.rects.sweep_caption, 10000);
    for (const n of ['sweep_x_n', 'sweep_y_log', 'sweep_run', 'tune_run', 'sweep_figure', 'sweep_caption']) {
      assert.ok(inside(w.rects[n], vw, vh) && within(w.rects[n], w.rects.panel_tabs),
        `${n} on the sweep tab at ${vw}×${vh}: ${JSON.stringify(w.rects[n])} in ${JSON.stringify(w.rects.panel_tabs)}`);
    }
    await page.screenshot({ path: path.join(artifacts, `layout-sweep-${vw}x${vh}.png`) });
    await click('tab_plots');
    // The arm view takes the room there is: wider on the wider screen.
    console.log(`layout: ${vw}×${vh}: arm view ${s.rects.arm_view[2].toFixed(0)}×${s.rects.arm_view[3].toFixed(0)}, ` +
      `plot ${s.rects.plot_rate0[2].toFixed(0)}×${s.rects.plot_rate0[3].toFixed(0)}`);
    views.push(s.rects.arm_view);
  }
  const [small, large] = views;
  assert.ok(large[2] > 1.3 * small[2] && large[3] > 1.3 * small[3],
    `the arm view grows with the screen: ${small} at 1366×768, ${large} at 1920×1080`);
  await page.setViewportSize({ width: 1400, height: 900 });
  await click('compare');
  await click('compare_off');
  await until('the comparison ended', (s) => !s.status.twin, 10000);
  assert.deepEqual(consoleErrors, []);
});

test('the caution-and-warning strip lights "torque limit" on fig14 and "rate limit" at full stick loaded', async () => {
  await page.goto(`${url}?scenario=fig14`);
  const s = await until('the torque limit lit on fig14', (s) => s.status && s.status.scenario === 'fig14' &&
    s.caution.includes('torque limit'), 60000);
  assert.ok(s.telemetry.torque_saturated.some((b) => b), JSON.stringify(s.telemetry.torque_saturated));
  assert.ok(inside(s.rects.caution, 1400, 900) && s.rects.caution_torque_limit, JSON.stringify(s.rects.caution));
  await page.goto(url);
  await until('fig13 loaded', (s) => s.status && s.status.scenario === 'fig13' && s.status.settings.payload && s.status.t > 0.5, 60000);
  await page.mouse.click(1000, 600);
  await page.keyboard.down('d');
  const r = await until('the rate limit lit', (s) => s.status.command.rates[1] > 0 && s.caution.includes('rate limit'), 20000);
  await page.keyboard.up('d');
  assert.ok(r.telemetry.joint_scale > 1 || r.telemetry.cartesian_scale > 1, 'the rates were scaled down');
  console.log(`caution: full stick ẋ ${(100 * r.status.command.rates[1]).toFixed(2)} cm/s commanded, ` +
    `${(100 * r.telemetry.pose_rate_ref[1]).toFixed(2)} cm/s delivered (s ${r.telemetry.joint_scale.toFixed(2)})`);
  assert.deepEqual(consoleErrors, []);
});

test('a trainee flies berth at 1366×768: the brief and the goal in sight, no grade until the debrief', async () => {
  await page.setViewportSize({ width: 1366, height: 768 });
  try {
    await page.goto(`${url}?task=berth`);
    const s0 = await until('berth flying', (s) => s.status && s.status.scenario === 'berth' && s.task &&
      s.rects.task_brief && s.rects.arm_task_goal_ring, 60000);
    assert.equal(s0.task.state, 'flying');
    assert.equal(s0.task.grade, null, 'no grade while flying');
    assert.ok(['on track', 'at risk'].includes(s0.task.outlook), s0.task.outlook);
    for (const n of ['task_brief', 'caution', 'arm_view']) assert.ok(inside(s0.rects[n], 1366, 768), `${n} inside`);
    // The goal is drawn at least 16 px across at the default zoom, in the goal's colour.
    const [tx, ty] = s0.rects.arm_task_target;
    const [rx, ry] = s0.rects.arm_task_goal_ring;
    assert.ok(rx - tx >= 7.5, `the goal ring's radius ${rx - tx} px`);
    const shot = PNG.sync.read(await page.screenshot({ path: path.join(artifacts, 'berth-start.png') }));
    const dpr = await page.evaluate(() => window.devicePixelRatio);
    const near = (x, y) => {
      let best = 255;
      for (let dx = -2; dx <= 2; dx++) for (let dy = -2; dy <= 2; dy++) {
        const i = (Math.floor((y + dy) * dpr) * shot.width + Math.floor((x + dx) * dpr)) * 4;
        const c = [shot.data[i], shot.data[i + 1], shot.data[i + 2]];
        best = Math.min(best, Math.max(...c.map((v, k) => Math.abs(v - [110, 230, 130][k]))));
      }
      return best;
    };
    assert.ok(near(rx, ry) <= 40, 'the goal ring is drawn in the goal colour');
    await click('instructor');
    const si = await until('the instructor panel open', (s) => s.rects.instructor_panel, 10000);
    assert.ok(inside(si.rects.instructor_panel, 1366, 768), JSON.stringify(si.rects.instructor_panel));
    checkLayout(si, 1366, 768, ['task_brief', 'instructor_panel']);
    await click('tab_plots');
    // Fly it at 2× with a gamepad's stick, as a careful trainee would: both axes toward the
    // berthing pose in proportion to the error (full stick 25 cm out, at most half of it),
    // the stick centred within 2 cm. The page answers a status request only between frames:
    // on a slow machine a turn of this loop takes more than a second of wall time, and the
    // gain is low enough to be stable with that delay (the error's time constant is about
    // 8 s of simulated time however often the loop turns).
    await click('speed_2×');
    const target = [13.169, 0.593];
    const stick = (e) => (Math.abs(e) < 0.02 ? 0 : Math.max(-0.5, Math.min(0.5, e / 0.25)));
    let s = await status();
    while (s.task.state === 'flying') {
      const [x, y] = [s.telemetry.pose[1], s.telemetry.pose[2]];
      await setGamepad([stick(target[0] - x), -stick(target[1] - y), 0, 0]);
      if (s.task.grade !== null) assert.fail(`a grade while flying: ${JSON.stringify(s.task)}`);
      await sleep(100);
      s = await status();
    }
    await setGamepad(null);
    const done = await until('the berth ended', (s) => s.task.state !== 'flying', 60000);
    const d = await until('the debrief with its categories', (s) => s.task.debrief && s.rects.debrief && s.task.categories, 30000);
    console.log(`training: berth flown with a stick at 2×: ${done.task.state} in ${done.task.elapsed_s.toFixed(1)} s, ` +
      `score ${d.task.score.toFixed(1)} (${d.task.grade}); ${d.task.categories.map(([c, m]) => `${c} ${m}`).join(', ')}`);
    assert.equal(done.task.state, 'passed', JSON.stringify(done.task));
    assert.ok(d.task.grade, 'graded once ended');
    assert.equal(d.task.deductions.length, 7, JSON.stringify(d.task.deductions));
    const lost = d.task.deductions.reduce((a, [, p]) => a + p, 0);
    assert.ok(Math.abs(Math.max(0, 100 - lost) - d.task.score) < 1e-9, `the deductions make the score: ${lost}`);
    assert.deepEqual(d.task.categories.map(([c]) => c),
      ['General Situational Awareness', 'Maneuvers/Task Performance', 'Hand-Controller Techniques']);
    assert.ok(inside(d.rects.debrief, 1366, 768), `the debrief on screen: ${JSON.stringify(d.rects.debrief)}`);
    await page.screenshot({ path: path.join(artifacts, 'berth-debrief.png') });
    await click('debrief_page_skills');
    await sleep(300);
    await page.screenshot({ path: path.join(artifacts, 'berth-skills.png') });
    assert.deepEqual(consoleErrors, []);
  } finally {
    await page.setViewportSize({ width: 1400, height: 900 });
  }
});

// Flies the `fast` task with the keys: full stick in −x, released short of the target
// (x = 10.469 m ± 10 cm), then taps to bring it in, as a trainee would. The taps go at
// 0.25×: a tap's length and the time between two looks at the arm are then simulated
// seconds of about a quarter of what the page takes to answer, short on any machine (at 1×
// a slow machine's late key-up made a tap move the arm farther than the tolerance).
async function flyFast() {
  await page.mouse.click(1000, 600);
  await page.keyboard.down('a');
  await until('close to the target', (s) => s.telemetry && s.telemetry.pose[1] < 10.75, 60000);
  await page.keyboard.up('a');
  await click('speed_0.25×');
  let s = await status();
  // A status read as the speed changes may come without the task's sheet: still flying.
  const flying = (s) => !s.task || s.task.state === 'flying';
  for (let i = 0; i < 400 && flying(s); i++) {
    await sleep(400);
    s = await status();
    if (s.task) assert.equal(s.task.state === 'flying' ? s.task.grade : null, null, 'no grade while flying');
    const x = s.telemetry.pose[1];
    const key = x > 10.54 ? 'a' : x < 10.40 ? 'd' : null;
    if (key && flying(s)) {
      await page.keyboard.down(key);
      await sleep(50);
      await page.keyboard.up(key);
    }
  }
  await click('speed_1×');
}

test('a task opened by its URL, flown with key presses, reaches its debrief', async () => {
  await page.goto(`${url}?task=fast`);
  const s0 = await until('the fast task loaded', (s) => s.status && s.status.scenario === 'fast' && s.task, 60000);
  assert.equal(s0.task.state, 'flying');
  assert.equal(s0.status.settings.payload, false);
  await flyFast();
  const done = await until('the task ended', (s) => s.task && s.task.state !== 'flying', 60000);
  assert.equal(done.task.state, 'passed', JSON.stringify(done.task));
  const d = await until('the debrief open', (s) => s.task.debrief && s.rects.debrief, 20000);
  console.log(`training: the fast task flown with the keys: ${d.task.state} in ${d.task.elapsed_s.toFixed(1)} s, ` +
    `score ${d.task.score.toFixed(1)} (${d.task.grade})`);
  // The recording, flown again in the page, scores what the worker scored, to the bit; the
  // debrief draws this flight's track, the best's (this one) and the reference's.
  const r = await until('the flight replayed in the page', (s) => s.task.replayed && s.task.tracks[1] > 0, 30000);
  assert.equal(r.task.replayed.score, r.task.score, JSON.stringify(r.task));
  assert.ok(r.task.tracks.every((n) => n > 10), JSON.stringify(r.task.tracks));
  // Measured, not asserted: the debrief flies flights again on the UI thread.
  console.log(`training: the longest a frame spent flying flights again for the debrief (on the UI thread): ` +
    `${(1000 * r.task.slowest_frame_s).toFixed(0)} ms`);
  const kept = JSON.parse(await page.evaluate(() => localStorage.getItem('rms-training-best')));
  assert.ok(kept.fast && kept.fast.flight && kept.fast.sheet.score === r.task.score, 'the best is kept with its flight');
  await page.screenshot({ path: path.join(artifacts, 'debrief.png') });
  assert.deepEqual(d.errors, [], 'no message was refused');
  // A second flight: the logbook keeps both, across sessions, and the progress page plots them.
  const first = d.task.logbook;
  await click('debrief_again');
  await until('flying again', (s) => s.task && s.task.state === 'flying' && !s.task.debrief, 20000);
  // This time with a gamepad's stick at 5×, in proportion to the error (full stick 50 cm out).
  await click('speed_5×');
  let f = await status();
  for (let i = 0; i < 600 && f.task.state === 'flying'; i++) {
    await setGamepad([Math.max(-1, Math.min(1, (10.469 - f.telemetry.pose[1]) / 0.5)), 0, 0, 0]);
    await sleep(100);
    f = await status();
  }
  await setGamepad(null);
  const again = await until('the second flight ended', (s) => s.task.state !== 'flying' && s.task.debrief, 90000);
  assert.equal(again.task.logbook, first + 1, 'two attempts in the logbook');
  await click('debrief_page_progress');
  const p = await until('the progress plot', (s) => s.rects.debrief_progress, 10000);
  assert.ok(p.rects.debrief_progress[2] > 100);
  const book = JSON.parse(await page.evaluate(() => localStorage.getItem('rms-training-logbook')));
  assert.equal(book.format, 'rms-logbook-1');
  assert.equal(book.attempts.filter((a) => a.task === 'fast').length, first + 1, 'kept in the browser');
  await page.screenshot({ path: path.join(artifacts, 'progress.png') });
  // The debrief at both screen sizes: every page button, the plot and the actions on screen.
  try {
    for (const [vw, vh] of [[1366, 768], [1920, 1080]]) {
      await page.setViewportSize({ width: vw, height: vh });
      await sleep(500);
      const b = await until(`the debrief laid out at ${vw}×${vh}`, (s) => s.rects.debrief && s.rects.debrief_progress, 10000);
      for (const n of ['debrief', 'debrief_page_score', 'debrief_page_tracks', 'debrief_progress', 'logbook_export',
        'debrief_again', 'debrief_download', 'task_brief', 'caution']) {
        assert.ok(inside(b.rects[n], vw, vh), `${n} on screen at ${vw}×${vh}: ${JSON.stringify(b.rects[n])}`);
      }
      await page.screenshot({ path: path.join(artifacts, `debrief-${vw}x${vh}.png`) });
    }
  } finally {
    await page.setViewportSize({ width: 1400, height: 900 });
  }
  assert.deepEqual(consoleErrors, []);
});

test('a link with faults opens a run that has them; a bad link is named and changes nothing', async () => {
  // The third is armed for a condition this run never meets.
  const faults = encodeURIComponent(JSON.stringify([{ at: 0.5, fault: { kind: 'drive_lost', joint: 1 } },
    { fault: { kind: 'latency', seconds: 1.5 } },
    { when: { kind: 'joint_below', joint: 0, angle: -9 }, fault: { kind: 'joint_locked', joint: 0 } }]));
  await page.goto(`${url}?scenario=fig23&controller=rms&faults=${faults}`);
  const s = await until('fig23 with its faults', (s) => s.status && s.status.scenario === 'fig23' &&
    s.status.faults.length === 2 && s.status.t > 1, 60000);
  assert.equal(s.status.settings.controller, 'rms');
  assert.deepEqual(s.status.faults.map((f) => f.kind).sort(), ['drive_lost', 'latency']);
  assert.equal(s.telemetry.tau[1], 0, "joint 2's drive is lost");
  assert.equal(s.status.armed.length, 1, JSON.stringify(s.status.armed));
  await click('copy_link');
  const shared = await until('the page made its link', (s) => s.link, 10000);
  assert.ok(shared.link.includes('scenario=fig23') && shared.link.includes('faults='), shared.link);
  assert.ok(decodeURIComponent(shared.link).includes('joint_below'), 'the armed fault is carried');
  assert.ok((await page.evaluate(() => location.search)).includes('faults='), 'the address bar has it');
  await page.goto(`${url}?task=nope`);
  const bad = await until('the bad link named', (s) => s.status && s.link_error, 60000);
  assert.ok(bad.link_error.includes('no such task'), bad.link_error);
  const later = await until('the default run going on', (s) => s.status.t > bad.status.t + 0.5, 20000);
  assert.equal(later.status.scenario, 'fig13');
  assert.deepEqual(consoleErrors, []);
});

