// The package's types: the WebAssembly module's API (dist/api.d.ts, written by wasm-bindgen
// from the Rust doc comments and src/types.rs; build.mjs cuts off its loader, which needs
// the DOM's types) and the entry points' own.

import type { StopReason, Telemetry } from "../dist/api.js";

export * from "../dist/api.js";

/** A run that stopped on a non-finite or runaway value (thrown by `step`, `run`, `runUntil`). */
export class RunStopped extends Error {
  constructor(message: string, stop: StopReason, telemetry: Telemetry);
  readonly name: "RunStopped";
  /** Why it stopped: time, quantity, value and the limit passed. */
  readonly stop: StopReason;
  /** The samples stepped in the call before the stop. */
  readonly telemetry: Telemetry;
}

/**
 * Instantiates the WebAssembly module (in a page or a worker: fetches `rms_js_bg.wasm`
 * beside the module, or `input`: a URL, a `Response`, the bytes or a compiled
 * `WebAssembly.Module`). Await it before anything else. In Node the module is ready on
 * import and this resolves at once.
 */
export default function init(input?: unknown): Promise<void>;

/** Instantiates the module from its bytes or a compiled `WebAssembly.Module`, at once (a no-op in Node). */
export function initSync(module: unknown): void;
