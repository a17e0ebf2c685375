// The package's entry for Node: the WebAssembly module is read from beside it and
// instantiated on import, so nothing needs an `init()` (it is there, and resolves at once,
// so that code written for the browser entry runs here unchanged).

import { readFileSync } from "node:fs";
import { __registerRunStopped, initSync as wasmInitSync } from "../dist/web/rms_js.js";
import { RunStopped } from "./run_stopped.js";

wasmInitSync({ module: readFileSync(new URL("../dist/web/rms_js_bg.wasm", import.meta.url)) });
__registerRunStopped(RunStopped);

export { Simulation, columnNames, defaultParams, scenario, scenarioNames } from "../dist/web/rms_js.js";
export { RunStopped };

/** Already done on import in Node: resolves at once. */
export default function init() {
  return Promise.resolve();
}

/** Already done on import in Node: does nothing. */
export function initSync() {}
