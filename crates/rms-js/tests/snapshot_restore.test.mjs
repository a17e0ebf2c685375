// A snapshot restored continues with the bits of the uninterrupted run, through a command
// still pending when it was taken (fig13's return to zero at 10 s).

import assert from "node:assert/strict";
import { test } from "node:test";
import { asset, assertSameTelemetry, concat, loadPackage } from "./support.mjs";

const { Simulation } = await loadPackage();
const fig13 = asset("assets/scenarios/fig13.json");

test("a run restored from its snapshot continues with the same bits", () => {
  const uninterrupted = new Simulation(fig13).run();
  const first = new Simulation(fig13);
  const before = first.step(1000);
  const text = first.snapshot();
  const restored = Simulation.restore(text, first.duration);
  assert.equal(restored.time, first.time);
  assert.equal(restored.sample, 1000);
  assert.equal(restored.snapshot(), text);
  const afterFirst = first.run();
  const afterRestored = restored.run();
  assertSameTelemetry(afterRestored, afterFirst, "restored against the original");
  assertSameTelemetry(concat(before, afterRestored), uninterrupted, "restored against uninterrupted");
  assert.equal(restored.snapshot(), first.snapshot(), "both end in the same state");
});

test("a snapshot parsed to an object restores the same run", () => {
  const sim = new Simulation(fig13);
  sim.step(300);
  const text = sim.snapshot();
  const fromObject = Simulation.restore(JSON.parse(text));
  assertSameTelemetry(fromObject.runUntil(5), Simulation.restore(text).runUntil(5), "object against text");
});

test("a restored run without a duration steps by time or samples, and run() says why not", () => {
  const sim = new Simulation(fig13);
  sim.step(10);
  const restored = Simulation.restore(sim.snapshot());
  assert.equal(restored.duration, undefined);
  assert.throws(() => restored.run(), { message: /has no duration: give one to restore\(\) or use runUntil/ });
  assertSameTelemetry(restored.runUntil(1), sim.runUntil(1), "runUntil after restore");
});
