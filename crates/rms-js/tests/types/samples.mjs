// Writes what the package's functions return, as JSON, into dist/check/ (npm run typecheck
// runs it before tsc): drift.ts compares each with the interface that types it, so a field
// added to or removed from the Rust core without its declaration fails the type check.

import { mkdirSync, writeFileSync } from "node:fs";
import { RunStopped, Simulation, defaultParams, scenario, scenarioNames } from "@rmsim/core";

const out = new URL("../../dist/check/", import.meta.url);
mkdirSync(out, { recursive: true });
const write = (name, value) => writeFileSync(new URL(`${name}.json`, out), JSON.stringify(value, null, 1));

write("params", defaultParams());
// The parameters a simulation holds with every optional field set (the scheme and the
// tolerance are left out of the defaults' JSON where they are the defaults).
const set = new Simulation(scenario("fig13"), { numerics: { scheme: "exponential", tolerance: 1e-9 } });
write("params_set", JSON.parse(set.snapshot()).params);
write("settings", new Simulation(scenario("fig13")).settings);
write("scenarios", scenarioNames().map(scenario));
try {
  new Simulation(scenario("fig13"), { numerics: { max_link_rate: 0.001 } }).run();
  throw new Error("the run did not stop");
} catch (e) {
  if (!(e instanceof RunStopped)) throw e;
  write("stop", e.stop);
}
