// A TypeScript user's program, type-checked by tsc against the package's declarations
// (npm run typecheck): the calls a page or a Node script makes, typed end to end. The
// `@ts-expect-error` lines are mistakes the types must catch.

import init, { RunStopped, Simulation, columnNames, defaultParams, scenario, scenarioNames } from "@rmsim/core";
import type { Column, OperatorCommand, ParamsInput, Scenario, Settings, StopReason, Telemetry } from "@rmsim/core";

await init();

const fig13: Scenario = scenario("fig13");
const heavier: ParamsInput = { payload: { mass: 1.1 * defaultParams().payload.mass } };
const sim = new Simulation(fig13, heavier);

const first: Telemetry = sim.step(100);
const rates: Float64Array = first.theta_dot;
const name: Column = columnNames()[0];
const ramp: OperatorCommand = { mode: "cartesian", rates: [0, 0.01, 0], profile: { kind: "ramp", time: 2 } };
sim.setOperatorCommand(ramp);

const settings: Settings = sim.settings;
sim.setSettings({ ...settings, controller: "modified", gains: { ...settings.gains, kp_link: 6 } });

let why: StopReason | undefined;
let samplesBeforeStop = 0;
try {
  sim.run();
} catch (e) {
  if (!(e instanceof RunStopped)) throw e;
  why = e.stop;
  samplesBeforeStop = e.telemetry.t.length;
}
why ??= sim.stopped;
const restored = Simulation.restore(sim.snapshot(), fig13.duration);

// (No console without Node's or the DOM's types: what a program would print.)
export const report: (string | number | undefined)[] = [
  scenarioNames().length, rates.length, name, why?.quantity, samplesBeforeStop, restored.time, restored.stoppedMessage,
];

// @ts-expect-error: three rates, not two
sim.setOperatorCommand({ rates: [0, 0.01] });
// @ts-expect-error: no such controller
sim.setSettings({ ...settings, controller: "pid" });
// @ts-expect-error: a parameter set's fields are the model's
new Simulation(fig13, { payload: { colour: 1 } });
// @ts-expect-error: a set of rate limits is given whole (the core would refuse the missing fields)
new Simulation(fig13, { rate_limits: { loaded: { x_dot: 0.1 } } });
// @ts-expect-error: no such column
first.theta_dott;
// @ts-expect-error: settings are an object, not JSON text to parse
JSON.parse(sim.settings);
