// The package's entry for web pages, workers and bundlers: the WebAssembly module is
// fetched and instantiated by `init()` (once; later calls return the same promise), or
// from bytes by `initSync(bytes)`. Node takes js/node.js instead (the "node" condition of
// package.json's exports), which needs no init.

import wasmInit, { __registerRunStopped, initSync as wasmInitSync } from "../dist/web/rms_js.js";
import { RunStopped } from "./run_stopped.js";

export { Simulation, columnNames, defaultParams, scenario, scenarioNames } from "../dist/web/rms_js.js";
export { RunStopped };

let ready;

/**
 * Fetches and instantiates the WebAssembly module: `rms_js_bg.wasm` beside the module by
 * default, or `input` (a URL, a `Response`, the bytes or a compiled `WebAssembly.Module`).
 * Call it, and await it, before anything else.
 */
export default function init(input) {
  // wasm-bindgen's own form, `{ module_or_path }`, is taken as it is.
  const given = input === undefined || (typeof input === "object" && "module_or_path" in input) ? input : { module_or_path: input };
  ready ??= wasmInit(given).then(
    () => __registerRunStopped(RunStopped),
    (error) => {
      ready = undefined; // a failed fetch may be retried
      throw error;
    },
  );
  return ready;
}

/** Instantiates the module from its bytes or a compiled `WebAssembly.Module`, at once. */
export function initSync(module) {
  wasmInitSync(typeof module === "object" && module !== null && "module" in module ? module : { module });
  __registerRunStopped(RunStopped);
  ready = Promise.resolve();
}
