// The declarations against what the package returns (written by samples.mjs): the same
// fields at every level, each a number, string or boolean where the declaration says so.
// JSON modules type arrays as arrays and literals as their kinds, so both sides are
// compared by their shapes.

import type { Params, Scenario, Settings, StopReason } from "@rmsim/core";
import params from "../../dist/check/params.json" with { type: "json" };
import paramsSet from "../../dist/check/params_set.json" with { type: "json" };
import scenarios from "../../dist/check/scenarios.json" with { type: "json" };
import settings from "../../dist/check/settings.json" with { type: "json" };
import stop from "../../dist/check/stop.json" with { type: "json" };

/** A type's structure: tuples as arrays, literals as their kinds, optional fields kept. */
type Shape<T> = T extends readonly (infer E)[]
  ? Shape<E>[]
  : T extends object
    ? { [K in keyof T]: Shape<T[K]> }
    : T extends number
      ? number
      : T extends string
        ? string
        : T extends boolean
          ? boolean
          : T;
/** The same, with every field required. */
type Full<T> = T extends readonly (infer E)[] ? Full<E>[] : T extends object ? { [K in keyof T]-?: Full<T[K]> } : Shape<T>;
type Same<A, B> = [A] extends [B] ? ([B] extends [A] ? true : false) : false;
/** Every key of every member of a union. */
type Keys<T> = T extends unknown ? keyof T : never;

// Every field of the defaults and of the settings, at every level, in the declaration and back.
// The parameters with their optional fields set have every field of the declaration and no
// other; the defaults are a `Params` (without the optional ones).
export const paramsMatch: Same<Full<Params>, Full<typeof paramsSet>> = true;
export const defaults: Shape<Params> = params;
export const settingsMatch: Same<Full<Settings>, Full<typeof settings>> = true;
// Every bundled scenario is a Scenario, and uses no field the declaration lacks.
export const bundled: Shape<Scenario>[] = scenarios;
export const noUndeclaredScenarioField: [Exclude<Keys<(typeof scenarios)[number]>, keyof Scenario>] extends [never] ? true : false = true;
export const noUndeclaredCommandField: [Exclude<Keys<(typeof scenarios)[number]["command"]>, keyof Scenario["command"]>] extends [never] ? true : false = true;
// A stop reason's fields.
export const stopFields: Same<keyof StopReason, keyof typeof stop> = true;
export const stopShape: Shape<StopReason> = stop;
