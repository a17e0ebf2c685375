// The error a stopped run throws: a real subclass of Error, so that `instanceof` works.
// The WebAssembly module constructs it (the entry points register it once the module is
// instantiated: src/error.rs).

/** A run that stopped on a non-finite or runaway value. */
export class RunStopped extends Error {
  /**
   * @param {string} message the core's reason, as `rmsim` prints it
   * @param {import("../dist/api.js").StopReason} stop the reason as an object
   * @param {import("../dist/api.js").Telemetry} telemetry the samples stepped in the call before the stop
   */
  constructor(message, stop, telemetry) {
    super(message);
    this.name = "RunStopped";
    this.stop = stop;
    this.telemetry = telemetry;
  }
}
