// The package as a user installs it: `npm pack` of crates/rms-js, the tarball installed into
// a fresh project outside the checkout (no registry needed: it has no dependencies), and
// imported there by its name. It holds the module, the entries and the types, nothing of the
// Rust sources, and runs fig13 to the CSV's bits.

import assert from "node:assert/strict";
import { test } from "node:test";
import { spawnSync } from "node:child_process";
import { mkdirSync, writeFileSync } from "node:fs";
import { join } from "node:path";
import { assertBuilt, inTempDir, pkgDir, root, runCsv } from "./support.mjs";

function npm(args, cwd) {
  const run = spawnSync("npm", [...args, "--no-audit", "--no-fund", "--loglevel=error"], { cwd, encoding: "utf8" });
  assert.equal(run.status, 0, `npm ${args.join(" ")}: ${run.stderr}`);
  return run.stdout;
}

test("the packed package installs outside the checkout and runs fig13 to the CSV's bits", () => {
  assertBuilt();
  inTempDir((dir) => {
    const [packed] = JSON.parse(npm(["pack", "--json", "--pack-destination", dir], pkgDir));
    const files = packed.files.map((f) => f.path).sort();
    for (const needed of ["js/index.js", "js/node.js", "js/index.d.ts", "js/run_stopped.js", "dist/api.d.ts", "dist/web/rms_js.js", "dist/web/rms_js_bg.wasm", "dist/LICENSE-MIT", "dist/LICENSE-APACHE", "package.json", "README.md"]) {
      assert.ok(files.includes(needed), `the package lacks ${needed}: ${files.join(", ")}`);
    }
    assert.deepEqual(files.filter((f) => /^(src|tests|node_modules)\/|Cargo|build\.mjs/.test(f)), [], "sources packed");

    const project = join(dir, "project");
    mkdirSync(project);
    writeFileSync(join(project, "package.json"), JSON.stringify({ name: "user", private: true, type: "module" }));
    npm(["install", "--offline", join(dir, packed.filename)], project);
    const script = [
      'import init, { Simulation, RunStopped, scenario, scenarioNames, columnNames } from "@rmsim/core";',
      "await init();",
      'const run = new Simulation(scenario("fig13")).run();',
      'let stopped = "none";',
      'try { new Simulation(scenario("fig13"), { numerics: { max_link_rate: 0.001 } }).run(); } catch (e) { stopped = e instanceof RunStopped ? e.stop.quantity : String(e); }',
      'console.log(JSON.stringify({ names: scenarioNames().length, columns: columnNames(), rows: run.t.length, last: String(run.x_dot.at(-1)), stopped }));',
    ].join("\n");
    const done = spawnSync(process.execPath, ["--input-type=module", "-e", script], { cwd: project, encoding: "utf8" });
    assert.equal(done.status, 0, done.stderr);
    const out = JSON.parse(done.stdout);
    const csv = runCsv(join(root, "assets/scenarios/fig13.json"));
    assert.deepEqual(out.columns, csv.names);
    assert.equal(out.rows, csv.rows);
    assert.equal(out.last, String(csv.columns.x_dot.at(-1)));
    assert.equal(out.names, 30);
    assert.equal(out.stopped, "link rate of joint 3");
  });
});
