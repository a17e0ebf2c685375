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
  ready ??= wasmInit(input === undefined ? undefined : { module_or_path: input }).then(() => {
    __registerRunStopped(RunStopped);
  });
  return ready;
}

/** Instantiates the module from its bytes or a compiled `WebAssembly.Module`, at once. */
export function initSync(module) {
  wasmInitSync({ module });
  __registerRunStopped(RunStopped);
  ready ??= Promise.resolve();
}
