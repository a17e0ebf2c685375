// After `wasm-pack build --target web --out-dir dist/web` (npm run build): the module
// optimized by Binaryen's wasm-opt, and the package's type declarations.
//
// wasm-opt comes from the `binaryen` package (a devDependency at the lock file's version:
// Binaryen compiled to JavaScript, nothing downloaded at build time), not through wasm-pack,
// which would fetch a native binary. `-O2` keeps IEEE arithmetic as it is (no fast-math
// pass), so the module's numbers stay the CSV's bits, which the Node tests check on the
// optimized module; it is about 20 % smaller (1.10 → 0.88 MB here) for some 30 s of one core.
//
// wasm-bindgen's .d.ts ends with its loader's declarations (`InitInput`, `initSync`, the
// default `init`), typed with the DOM's `RequestInfo`, `Response` and `WebAssembly` names;
// the package declares its own loader (js/index.d.ts), so the API is cut off before them
// into dist/api.d.ts, which then needs no lib beyond ES2022. wasm-pack's .gitignore in
// dist/web (`*`) would keep the module out of `npm pack`: it goes. The licence files come
// from the repository's root.

import { execFileSync } from "node:child_process";
import { copyFileSync, existsSync, readFileSync, renameSync, rmSync, writeFileSync } from "node:fs";
import { fileURLToPath } from "node:url";

const here = new URL("./", import.meta.url);

// `npm pack` and `npm publish` (prepack): the package is built, or they stop (npm would
// otherwise pack a package without its module, silently skipping the missing files).
if (process.argv.includes("--check")) {
  for (const file of ["dist/web/rms_js.js", "dist/web/rms_js_bg.wasm", "dist/api.d.ts", "dist/LICENSE-MIT"]) {
    if (!existsSync(new URL(file, here))) {
      console.error(`${file} is missing: run \`npm run build\` first`);
      process.exit(1);
    }
  }
  process.exit(0);
}

// The features Rust's wasm32-unknown-unknown target enables by default; wasm-opt refuses a
// module that uses one not listed, so a new default shows here as a build error.
const features = ["bulk-memory", "nontrapping-float-to-int", "sign-ext", "mutable-globals", "reference-types", "multivalue"];
const wasm = fileURLToPath(new URL("dist/web/rms_js_bg.wasm", here));
const wasmOpt = fileURLToPath(new URL("node_modules/binaryen/bin/wasm-opt", here));
execFileSync(process.execPath, [wasmOpt, "-O2", ...features.map((f) => `--enable-${f}`), wasm, "-o", `${wasm}.opt`], { stdio: "inherit" });
renameSync(`${wasm}.opt`, wasm);

const generated = readFileSync(new URL("dist/web/rms_js.d.ts", here), "utf8");
const loader = "export type InitInput";
const cut = generated.indexOf(loader);
if (cut < 0) {
  throw new Error(`dist/web/rms_js.d.ts has no \`${loader}\`: wasm-bindgen's layout changed; see build.mjs`);
}
// `[Symbol.dispose]` (explicit resource management, `using`) is declared by wasm-bindgen on
// every class; its type needs ES2024's esnext.disposable lib. It stays in the module (where
// the engine has `Symbol.dispose`); its declaration goes, so that the types need ES2022
// alone. `free()` does the same.
const dispose = /^ *\[Symbol\.dispose\]\(\): void;\n/gm;
const api = generated.slice(0, cut).replace(dispose, "");
if (api.includes("Symbol.dispose")) {
  throw new Error("dist/web/rms_js.d.ts declares Symbol.dispose in a form build.mjs does not know");
}
writeFileSync(new URL("dist/api.d.ts", here), api.trimEnd() + "\n");
rmSync(new URL("dist/web/.gitignore", here), { force: true });
for (const licence of ["LICENSE-MIT", "LICENSE-APACHE"]) {
  copyFileSync(new URL(`../../${licence}`, here), new URL(`dist/${licence}`, here));
}
