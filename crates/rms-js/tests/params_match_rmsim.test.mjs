// A parameter set given to the package gives the run `rmsim run --params` makes, bit for bit; so
// do a wrong controller model (params.controller), the command governor (`--governor on`) and
// observed link states (`--link-states observed`).

import assert from "node:assert/strict";
import { test } from "node:test";
import { readFileSync, writeFileSync } from "node:fs";
import { join } from "node:path";
import { asset, assertSameTelemetry, inTempDir, loadPackage, parseCsv, rmsim, root, runCsv } from "./support.mjs";

const { Simulation } = await loadPackage();
const fig13Path = join(root, "assets/scenarios/fig13.json");

test("fig13 under another payload and backlash is rmsim run --params's CSV, to the bit", () => {
  const params = { payload: { mass: 20000 }, servo: { backlash: 0.002 } };
  const csv = inTempDir((dir) => {
    const path = join(dir, "params.json");
    writeFileSync(path, JSON.stringify(params));
    return runCsv(fig13Path, path);
  });
  const telemetry = new Simulation(asset("assets/scenarios/fig13.json"), JSON.stringify(params)).run();
  assertSameTelemetry(telemetry, csv.columns, "with --params");
  const defaults = new Simulation(asset("assets/scenarios/fig13.json")).run();
  assert.notDeepEqual(defaults.x, telemetry.x, "the parameters change the run");
});

test("a controller whose model of the plant is wrong (params.controller) is rmsim run --params's, to the bit", () => {
  const params = { controller: { mass: 1.25, spring: 0.8 } };
  const csv = inTempDir((dir) => {
    const path = join(dir, "params.json");
    writeFileSync(path, JSON.stringify(params));
    return runCsv(fig13Path, path);
  });
  const telemetry = new Simulation(asset("assets/scenarios/fig13.json"), params).run();
  assertSameTelemetry(telemetry, csv.columns, "with a model error");
  assert.throws(() => new Simulation(asset("assets/scenarios/fig13.json"), { controller: { mass: 0 } }), /controller\.mass/);
});

test("the command governor in a scenario is rmsim run --governor on's, to the bit", () => {
  const fig23Path = join(root, "assets/scenarios/fig23.json");
  const scenario = { ...JSON.parse(asset("assets/scenarios/fig23.json")), governor: "on" };
  const telemetry = new Simulation(scenario).run();
  const csv = inTempDir((dir) => {
    const out = join(dir, "run.csv");
    const run = rmsim(["run", fig23Path, "--governor", "on", "--csv", out]);
    assert.equal(run.status, 0, `rmsim run failed: ${run.stderr}`);
    return parseCsv(readFileSync(out, "utf8"));
  });
  assertSameTelemetry(telemetry, csv.columns, "governed");
  assert.ok(Math.min(...telemetry.governor_scale) < 0.5, "the governor scaled the command down");
});

test("observed link states in a scenario are rmsim run --link-states observed's, to the bit", () => {
  const scenario = { ...JSON.parse(asset("assets/scenarios/fig13.json")), link_states: "observed" };
  const telemetry = new Simulation(scenario).run();
  const csv = inTempDir((dir) => {
    const out = join(dir, "run.csv");
    const run = rmsim(["run", fig13Path, "--link-states", "observed", "--csv", out]);
    assert.equal(run.status, 0, `rmsim run failed: ${run.stderr}`);
    return parseCsv(readFileSync(out, "utf8"));
  });
  assertSameTelemetry(telemetry, csv.columns, "observed");
  const worst = Math.max(...telemetry.ql_est_err1.map(Math.abs), ...telemetry.ql_est_err2.map(Math.abs));
  assert.ok(worst > 0 && worst < 3.2e-4, `the estimate is off the links, within the ambiguity: ${worst}`);
});
