// A parameter set given to the package gives the run `rmsim run --params` makes, bit for bit.

import assert from "node:assert/strict";
import { test } from "node:test";
import { writeFileSync } from "node:fs";
import { join } from "node:path";
import { asset, assertSameTelemetry, inTempDir, loadPackage, root, runCsv } from "./support.mjs";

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
