// Hand-controller commands from JavaScript: the same commands at the scenario's times give
// the scenario's bits; JSON text and objects are the same command; profiles shape it.

import assert from "node:assert/strict";
import { test } from "node:test";
import { join } from "node:path";
import { asset, assertSameTelemetry, concat, loadPackage, root, runCsv } from "./support.mjs";

const { Simulation } = await loadPackage();
const fig13 = JSON.parse(asset("assets/scenarios/fig13.json"));
/** Fig. 13 with the hand controller at rest: its commands are to come from the test. */
const atRest = { ...fig13, command: { ...fig13.command, level: 0, hold: null } };

test("fig13's command given by hand at its times gives rmsim run's CSV, to the bit", () => {
  const csv = runCsv(join(root, "assets/scenarios/fig13.json"));
  const { axis, level, profile, start, hold } = fig13.command;
  assert.equal(axis, "theta");
  assert.equal(start, 0);
  const sim = new Simulation(atRest);
  sim.setOperatorCommand({ mode: "cartesian", rates: [level, 0, 0], profile });
  const parts = [];
  // The scenario's return to zero applies at the first sample at or after `start + hold`.
  while (sim.time < start + hold) {
    parts.push(sim.step());
  }
  sim.setOperatorCommand(JSON.stringify({ mode: "cartesian", rates: [0, 0, 0], profile }));
  parts.push(sim.run());
  assertSameTelemetry(concat(...parts), csv.columns, "commanded by hand");
});

test("a command as JSON text and as an object of explicit rates are the same command", () => {
  const fromText = new Simulation(atRest);
  fromText.setOperatorCommand('{"mode":"cartesian","rates":[0,0.01,0],"profile":{"kind":"step"}}');
  const fromObject = new Simulation(atRest);
  fromObject.setOperatorCommand({ rates: [0, 0.01, 0] });
  const a = fromText.runUntil(2);
  assertSameTelemetry(a, fromObject.runUntil(2), "text against object");
  const last = a.x_dot_ref.length - 1;
  assert.ok(Math.abs(a.x_dot_ref[last] - 0.01) < 1e-9, `commanded ẋ ${a.x_dot_ref[last]} m/s`);
  assert.ok(a.x[last] > a.x[0] + 0.005, `x moved from ${a.x[0]} to ${a.x[last]} m`);
});

test("a joint-mode command moves the commanded joint", () => {
  const sim = new Simulation(atRest);
  sim.setOperatorCommand({ mode: "joint", rates: [0, 0, 0.002] });
  const t = sim.runUntil(3);
  const last = t.qld3.length - 1;
  assert.ok(t.ql3[last] - t.ql3[0] > 0.002, `joint 3 moved ${t.ql3[last] - t.ql3[0]} rad`);
  assert.ok(Math.abs(t.ql1[last] - t.ql1[0]) < 0.1 * (t.ql3[last] - t.ql3[0]), "joint 1 stays");
});

test("a ramp reaches half the target rate halfway through its time; every profile is taken", () => {
  const sim = new Simulation(atRest);
  sim.setOperatorCommand({ rates: [0, 0.01, 0], profile: { kind: "ramp", time: 2 } });
  const t = sim.runUntil(1);
  const last = t.t.length - 1;
  const expected = (0.01 * t.t[last]) / 2;
  assert.ok(Math.abs(t.x_dot_ref[last] - expected) < 1e-4 * 0.01, `ẋ_ref ${t.x_dot_ref[last]}, expected ${expected}`);
  for (const profile of [{ kind: "step" }, { kind: "exponential", tau: 1 }, { kind: "ramped_acceleration", time: 2 }]) {
    sim.setOperatorCommand({ mode: "joint", rates: [0.001, 0, 0], profile });
    sim.step(10);
  }
});

test("settings changed from JavaScript take effect at the next sample", () => {
  const sim = new Simulation(fig13);
  const settings = sim.settings;
  assert.equal(settings.controller, "modified");
  const before = new Simulation(fig13).runUntil(3);
  sim.setSettings({ ...settings, controller: "rms" });
  assert.equal(sim.settings.controller, "modified", "not before the next sample");
  const after = sim.runUntil(3);
  assert.equal(sim.settings.controller, "rms");
  assert.notDeepEqual(after.qld1, before.qld1, "the RMS controller flies differently");
});
