// Fig. 13 through the package gives `rmsim run`'s CSV bit for bit: every column, every row,
// however the run is stepped, and whether the inputs come as JSON text or as objects.

import assert from "node:assert/strict";
import { test } from "node:test";
import { join } from "node:path";
import { asset, assertSameBits, assertSameTelemetry, concat, loadPackage, root, runCsv } from "./support.mjs";

const { Simulation, columnNames } = await loadPackage();
const fig13Path = join(root, "assets/scenarios/fig13.json");
const fig13 = asset("assets/scenarios/fig13.json");
const csv = runCsv(fig13Path);

test("the telemetry's columns are the CSV header's, in order", () => {
  assert.deepEqual(columnNames(), csv.names);
  assert.deepEqual(Object.keys(new Simulation(fig13).step(1)), csv.names);
});

test("fig13 run to its duration is every row of rmsim run's CSV, to the bit", () => {
  const sim = new Simulation(fig13);
  assert.equal(sim.duration, JSON.parse(fig13).duration);
  const telemetry = sim.run();
  assert.ok(csv.rows > 1000, `the CSV has ${csv.rows} rows`);
  for (const name of csv.names) {
    assertSameBits(telemetry[name], csv.columns[name], name);
  }
  assert.equal(sim.sample, csv.rows);
  assert.equal(sim.stopped, undefined);
});

test("stepping fig13 in pieces gives the same bits as rmsim run", () => {
  const sim = new Simulation(fig13);
  const parts = [sim.step(), sim.step(0), sim.step(999), sim.runUntil(20), sim.step(7), sim.run()];
  assert.equal(parts[1].t.length, 0);
  assertSameTelemetry(concat(...parts), csv.columns, "stepped in pieces");
});

test("the scenario and parameters as objects give the bits of JSON text", () => {
  const sim = new Simulation(JSON.parse(fig13), {});
  assertSameTelemetry(sim.run(), csv.columns, "from objects");
});
