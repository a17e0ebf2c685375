// The package built for web pages (`wasm-pack build --target web`), loaded as a page would
// load it but from bytes (`initSync`), gives fig13's CSV to the bit as the Node build does.

import assert from "node:assert/strict";
import { test } from "node:test";
import { existsSync, readFileSync } from "node:fs";
import { join } from "node:path";
import { pathToFileURL } from "node:url";
import { asset, assertSameTelemetry, root, runCsv, webPkgDir } from "./support.mjs";

test("the web build runs fig13 to rmsim run's CSV, to the bit", async () => {
  const entry = join(webPkgDir, "rms_js.js");
  assert.ok(
    existsSync(entry),
    `no web package at ${webPkgDir}: build it with wasm-pack build crates/rms-js --target web --out-dir pkg-web`,
  );
  const web = await import(pathToFileURL(entry).href);
  web.initSync({ module: readFileSync(join(webPkgDir, "rms_js_bg.wasm")) });
  const csv = runCsv(join(root, "assets/scenarios/fig13.json"));
  assert.deepEqual(web.columnNames(), csv.names);
  assertSameTelemetry(new web.Simulation(asset("assets/scenarios/fig13.json")).run(), csv.columns, "web build");
});
