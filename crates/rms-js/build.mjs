// After `wasm-pack build --target web --out-dir dist/web` (npm run build): the package's
// type declarations. wasm-bindgen's .d.ts ends with its loader's (`InitInput`, `initSync`,
// the default `init`), typed with the DOM's `RequestInfo`, `Response` and `WebAssembly`
// names; the package declares its own loader (js/index.d.ts), so the API is cut off
// before them into dist/api.d.ts, which then needs no lib beyond ES2022. wasm-pack's
// .gitignore in dist/web (`*`) would keep the module out of `npm pack`: it goes. The
// licence files come from the repository's root.

import { copyFileSync, readFileSync, rmSync, writeFileSync } from "node:fs";

const here = new URL("./", import.meta.url);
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
