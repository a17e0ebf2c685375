// The package's browser entry (js/index.js: what pages, workers and bundlers get from its
// exports), instantiated from bytes as a worker may (`initSync`), gives fig13's CSV to the
// bit as the Node entry does, and throws its own RunStopped class.

import assert from "node:assert/strict";
import { test } from "node:test";
import { readFileSync } from "node:fs";
import { join } from "node:path";
import { pathToFileURL } from "node:url";
import { asset, assertBuilt, assertSameTelemetry, pkgDir, root, runCsv, wasmDir } from "./support.mjs";

test("the browser entry runs fig13 to rmsim run's CSV, to the bit", async () => {
  assertBuilt();
  const web = await import(pathToFileURL(join(pkgDir, "js/index.js")).href);
  web.initSync(readFileSync(join(wasmDir, "rms_js_bg.wasm")));
  await web.default(); // init() after initSync: resolves, instantiates nothing twice
  const csv = runCsv(join(root, "assets/scenarios/fig13.json"));
  assert.deepEqual(web.columnNames(), csv.names);
  assertSameTelemetry(new web.Simulation(asset("assets/scenarios/fig13.json")).run(), csv.columns, "browser entry");
  const sim = new web.Simulation(web.scenario("fig13"), { numerics: { max_link_rate: 0.001 } });
  assert.throws(() => sim.run(), (e) => e instanceof web.RunStopped && e.stop.limit === 0.001);
});
