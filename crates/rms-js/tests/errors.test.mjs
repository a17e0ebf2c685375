// Bad input throws a JavaScript Error with the core's message (as `rmsim` prints it after
// the file name), a run that stops throws RunStopped with the samples before the stop, and
// nothing leaves the simulation unusable.

import assert from "node:assert/strict";
import { test } from "node:test";
import { readFileSync, writeFileSync } from "node:fs";
import { join } from "node:path";
import { asset, assertSameTelemetry, inTempDir, loadPackage, parseCsv, rmsim, root } from "./support.mjs";

const { RunStopped, Simulation, scenario, scenarioNames } = await loadPackage();
const fig13Path = join(root, "assets/scenarios/fig13.json");
const fig13 = asset("assets/scenarios/fig13.json");

/** What `rmsim run` says of `scenario` (text) and `params` (text or undefined), its
 * message after `rmsim: PATH: `, and the rows it kept. */
function cliError(scenario, params) {
  return inTempDir((dir) => {
    const scenarioPath = join(dir, "scenario.json");
    writeFileSync(scenarioPath, scenario);
    const args = ["run", scenarioPath, "--csv", join(dir, "out.csv")];
    if (params !== undefined) {
      writeFileSync(join(dir, "params.json"), params);
      args.push("--params", join(dir, "params.json"));
    }
    const run = rmsim(args);
    assert.notEqual(run.status, 0, "rmsim run should fail");
    const message = run.stderr.trim().replace(/^rmsim: /, "");
    for (const path of [scenarioPath, join(dir, "params.json")]) {
      if (message.startsWith(`${path}: `)) {
        return { message: message.slice(path.length + 2) };
      }
    }
    const kept = message.match(/^(.*); the rows so far are in (.*)$/);
    assert.ok(kept, `unexpected rmsim message: ${message}`);
    return { message: kept[1], rows: parseCsv(readFileSync(kept[2], "utf8")) };
  });
}

/** Asserts `body` throws an Error whose message is exactly `message`. */
function throwsWith(body, message) {
  assert.throws(body, (e) => {
    assert.ok(e instanceof Error, `threw ${typeof e}: ${e}`);
    assert.equal(e.message, message);
    return true;
  });
}

test("a bad scenario throws the message rmsim prints", () => {
  for (const scenario of ['{"name": "x", "duration": 1}', "not json", JSON.stringify({ ...JSON.parse(fig13), duration: -1 })]) {
    throwsWith(() => new Simulation(scenario), cliError(scenario).message);
  }
});

test("a bad parameter set throws the message rmsim prints", () => {
  for (const params of ['{"servo": {"n": "x"}}', '{"servo": {"n": -5}}', '{"payload": {"colour": 1}}']) {
    throwsWith(() => new Simulation(fig13, params), cliError(fig13, params).message);
  }
});

test("a run that stops throws RunStopped with the core's reason and rmsim's rows", () => {
  const params = '{"numerics": {"max_link_rate": 0.001}}';
  const cli = cliError(fig13, params);
  const sim = new Simulation(fig13, params);
  let stopped;
  assert.throws(() => sim.run(), (e) => {
    stopped = e;
    return e instanceof RunStopped && e instanceof Error;
  });
  assert.equal(stopped.name, "RunStopped");
  assert.equal(stopped.message, cli.message);
  assert.equal(stopped.stop.quantity, "link rate of joint 3");
  assert.ok(stopped.stop.t > 0 && stopped.stop.limit === 0.001, JSON.stringify(stopped.stop));
  assertSameTelemetry(stopped.telemetry, cli.rows.columns, "the rows before the stop");
  assert.equal(sim.stoppedMessage, cli.message);
  assert.deepEqual(sim.stopped, stopped.stop);
  assert.equal(typeof sim.stopped.value, "number");
  assert.throws(() => sim.step(), (e) => e instanceof RunStopped && e.telemetry.t.length === 0);
});

test("a bad operator command or setting throws the core's message and changes nothing", () => {
  const sim = new Simulation(fig13);
  throwsWith(
    () => sim.setOperatorCommand({ rates: [200, 0, 0] }),
    "operator command `rates[0]` = 200 rad/s is out of range: must be in [-100, 100] rad/s",
  );
  assert.throws(() => sim.setOperatorCommand({ rates: [0, 0, 0], speed: 1 }), {
    message: /^operator command: `speed`: unknown field `speed`/,
  });
  assert.throws(() => sim.setOperatorCommand({ profile: { kind: "ramp", time: 0 } }), {
    message: /^operator command `profile.time` = 0 s is out of range/,
  });
  assert.throws(() => sim.setSettings({ controller: "pid" }), { message: /^settings: `controller`: unknown variant `pid`/ });
  const untouched = new Simulation(fig13);
  assertSameTelemetry(sim.step(100), untouched.step(100), "after the refused commands");
});

test("bad arguments throw, naming the argument", () => {
  throwsWith(() => new Simulation(42), "scenario: expected JSON text or an object");
  throwsWith(() => new Simulation(fig13, true), "params: expected JSON text or an object");
  const sim = new Simulation(fig13);
  for (const n of [-1, 0.5, NaN, 1e9]) {
    assert.throws(() => sim.step(n), { message: /a whole number of samples from 0 to 1e8/ });
  }
  for (const t of [NaN, -1, Infinity]) {
    assert.throws(() => sim.runUntil(t), { message: /^runUntil\(.*\): a time from 0 to/ });
  }
  const cyclic = {};
  cyclic.self = cyclic;
  throwsWith(() => sim.setOperatorCommand(cyclic), "operator command: JSON.stringify cannot write this object");
  assert.equal(sim.sample, 0, "nothing was stepped");
});

test("a bad snapshot throws the core's message", () => {
  assert.throws(() => Simulation.restore("{}"), { message: /^snapshot: missing field `params`/ });
  const sim = new Simulation(fig13);
  sim.step(10);
  const snapshot = JSON.parse(sim.snapshot());
  snapshot.state.sample = 1e9;
  assert.throws(() => Simulation.restore(snapshot), { message: /^snapshot: sample 1000000000 is beyond the longest run/ });
});

test("a bundled scenario is an object, and an unknown name is named with the bundled ones", () => {
  assert.equal(scenarioNames().length, 30);
  assert.deepEqual(scenario("fig13"), JSON.parse(fig13));
  assert.notEqual(scenario("fig13"), scenario("fig13"), "a fresh copy each call");
  assert.throws(() => scenario("fig99"), { message: /^no bundled scenario "fig99": the bundled ones are fig11, fig12, / });
});
