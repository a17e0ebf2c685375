// What the package's Node tests share: the package (`@rmsim/core`, this folder's parent,
// built by `npm run build`), `rmsim` (the CLI whose CSV the package must match to the bit),
// and comparisons of numbers by their bits.

import assert from "node:assert/strict";
import { spawnSync } from "node:child_process";
import { existsSync, mkdtempSync, readFileSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import { dirname, join, resolve } from "node:path";
import { fileURLToPath } from "node:url";

const here = dirname(fileURLToPath(import.meta.url));

/** The repository's root. */
export const root = resolve(here, "../../..");

/** The package's folder (crates/rms-js). */
export const pkgDir = resolve(here, "..");

/** The WebAssembly build in it (`npm run build`: wasm-pack's web target). */
export const wasmDir = join(pkgDir, "dist/web");

/** The CLI, `RMSIM` or `target/release/rmsim`. */
export const rmsimPath = resolve(process.env.RMSIM ?? join(root, "target/release/rmsim"));

/** A file of the repository, as text. */
export function asset(path) {
  return readFileSync(join(root, path), "utf8");
}

/** Fails naming the build command when the WebAssembly build is missing. */
export function assertBuilt() {
  assert.ok(
    existsSync(join(wasmDir, "rms_js_bg.wasm")) && existsSync(join(pkgDir, "dist/api.d.ts")),
    `no build in ${wasmDir}: run \`npm run build\` in crates/rms-js`,
  );
}

/** The package as Node imports it by its name (`@rmsim/core`: its exports' "node" entry). */
export async function loadPackage() {
  assertBuilt();
  return import("@rmsim/core");
}

/** Runs `rmsim` with `args`; its exit status, standard output and error. */
export function rmsim(args) {
  assert.ok(existsSync(rmsimPath), `no rmsim at ${rmsimPath}: build it with cargo build --release --bin rmsim`);
  const run = spawnSync(rmsimPath, args, { encoding: "utf8" });
  assert.equal(run.error, undefined, `cannot run ${rmsimPath}: ${run.error}`);
  return run;
}

/** In a fresh temporary folder, calls `body(dir)`; removes the folder after. */
export function inTempDir(body) {
  const dir = mkdtempSync(join(tmpdir(), "rms-js-"));
  try {
    return body(dir);
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
}

/**
 * `rmsim run SCENARIO [--params PARAMS] --csv OUT` read back: the header's names and a
 * Float64Array per column, each number parsed from its text (the shortest text that reads
 * back to the run's bits, so parsing gives the bits).
 */
export function runCsv(scenarioPath, paramsPath) {
  return inTempDir((dir) => {
    const out = join(dir, "run.csv");
    const params = paramsPath === undefined ? [] : ["--params", paramsPath];
    const run = rmsim(["run", scenarioPath, ...params, "--csv", out]);
    assert.equal(run.status, 0, `rmsim run failed: ${run.stderr}`);
    return parseCsv(readFileSync(out, "utf8"));
  });
}

/** A CSV's header names and one Float64Array per column. */
export function parseCsv(text) {
  const [header, ...lines] = text.trimEnd().split("\n");
  const names = header.split(",");
  const columns = Object.fromEntries(names.map((n) => [n, new Float64Array(lines.length)]));
  lines.forEach((line, i) => {
    const fields = line.split(",");
    assert.equal(fields.length, names.length, `row ${i + 1} has ${fields.length} fields`);
    fields.forEach((field, j) => {
      const value = Number(field);
      assert.ok(field !== "" && !Number.isNaN(value), `row ${i + 1}, ${names[j]}: \`${field}\` is not a number`);
      columns[names[j]][i] = value;
    });
  });
  return { names, columns, rows: lines.length };
}

/** The bit patterns of `values` (64-bit unsigned integers). */
export function bits(values) {
  return new BigUint64Array(Float64Array.from(values).buffer);
}

/** Asserts `actual` and `expected` hold the same numbers bit for bit; `what` names them. */
export function assertSameBits(actual, expected, what) {
  assert.ok(actual instanceof Float64Array, `${what}: not a Float64Array`);
  assert.equal(actual.length, expected.length, `${what}: ${actual.length} values, expected ${expected.length}`);
  const a = bits(actual);
  const e = bits(expected);
  const i = a.findIndex((b, k) => b !== e[k]);
  assert.equal(i, -1, i < 0 ? "" : `${what}[${i}] = ${actual[i]}, expected ${expected[i]} (bits differ)`);
}

/** Asserts two telemetry objects hold the same columns with the same bits. */
export function assertSameTelemetry(actual, expected, what) {
  assert.deepEqual(Object.keys(actual), Object.keys(expected), `${what}: columns differ`);
  for (const name of Object.keys(expected)) {
    assertSameBits(actual[name], expected[name], `${what}: ${name}`);
  }
}

/** The columns of `parts`, one after another: the telemetry of consecutive calls as one. */
export function concat(...parts) {
  const names = Object.keys(parts[0]);
  return Object.fromEntries(
    names.map((n) => {
      const out = new Float64Array(parts.reduce((len, p) => len + p[n].length, 0));
      let at = 0;
      for (const p of parts) {
        out.set(p[n], at);
        at += p[n].length;
      }
      return [n, out];
    }),
  );
}
