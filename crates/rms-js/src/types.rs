//! TypeScript types that wasm-bindgen cannot derive, written into the package's `.d.ts`:
//! `Column` and `Telemetry`, generated at compile time from the core's CSV header (one
//! list of columns, the core's), and the JSON forms of the core's operator command.

use wasm_bindgen::prelude::wasm_bindgen;

/// The declarations of `Column` and `Telemetry`, built from the CSV header.
#[allow(dead_code, reason = "read by the typescript_custom_section below, invisible to dead-code analysis")]
mod column_type {
    use rms_core::csv::HEADER;

    /// Before the header's names.
    const COLUMN_OPEN: &str = "/** A column of `rmsim run`'s CSV (`rms_core::csv::HEADER`), in its order. */\n\
    export type Column = \"";

    /// After them.
    const COLUMN_CLOSE: &str = "\";\n\n\
    /**\n \
    * Telemetry of the samples stepped in one call: one `Float64Array` per CSV column, a value\n \
    * per sample, the very numbers of `rmsim run`'s CSV (SI units, angles in radians; flags\n \
    * such as `torque_sat1` or `near_singular` are 0 or 1).\n \
    */\n\
    export type Telemetry = Record<Column, Float64Array>;\n";

    /// Between two names: each comma of the header.
    const COLUMN_SEPARATOR: &str = "\" | \"";

    /// The length of `Column`'s declaration.
    const fn column_type_len() -> usize {
        let mut commas = 0;
        let bytes = HEADER.as_bytes();
        let mut i = 0;
        while i < bytes.len() {
            if bytes[i] == b',' {
                commas += 1;
            }
            i += 1;
        }
        COLUMN_OPEN.len() + HEADER.len() + commas * (COLUMN_SEPARATOR.len() - 1) + COLUMN_CLOSE.len()
    }

    /// Copies `from` into `out` at `at`; the index after it.
    const fn put(out: &mut [u8], at: usize, from: &[u8]) -> usize {
        let mut i = 0;
        while i < from.len() {
            out[at + i] = from[i];
            i += 1;
        }
        at + from.len()
    }

    /// `Column`'s and `Telemetry`'s declarations, as bytes.
    const COLUMN_TYPE_BYTES: [u8; column_type_len()] = {
        let mut out = [0u8; column_type_len()];
        let mut at = put(&mut out, 0, COLUMN_OPEN.as_bytes());
        let header = HEADER.as_bytes();
        let mut i = 0;
        while i < header.len() {
            at = if header[i] == b',' {
                put(&mut out, at, COLUMN_SEPARATOR.as_bytes())
            } else {
                put(&mut out, at, &[header[i]])
            };
            i += 1;
        }
        put(&mut out, at, COLUMN_CLOSE.as_bytes());
        out
    };

    /// `Column`'s and `Telemetry`'s declarations.
    pub const TEXT: &str = match std::str::from_utf8(&COLUMN_TYPE_BYTES) {
        Ok(text) => text,
        Err(_) => panic!("the CSV header is not UTF-8"),
    };
}

#[wasm_bindgen(typescript_custom_section)]
const COLUMN_TYPE: &str = column_type::TEXT;

#[wasm_bindgen(typescript_custom_section)]
const OPERATOR_COMMAND_TYPE: &str = r#"
/** Where the hand-controller rates are expressed: `[θ̇, ẋ, ẏ]` at the point of resolution, or joint rates. */
export type CommandMode = "cartesian" | "joint";

/**
 * How the commanded rate moves to a new hand-controller target: at once (`step`), linearly
 * over `time` s (`ramp`, (50)-(52) of the report), exponentially with time constant `tau` s,
 * or with ramped acceleration reaching the target at `time` s. Times are in [1e-3, 1e4] s.
 */
export type Profile =
  | { kind: "step" }
  | { kind: "ramp"; time: number }
  | { kind: "exponential"; tau: number }
  | { kind: "ramped_acceleration"; time: number };

/**
 * One hand-controller setting, the core's `OperatorCommand` in its JSON form; a field left
 * out keeps its default (`mode` "cartesian", `rates` zero, `profile` a step).
 */
export interface OperatorCommand {
  /** Cartesian (default) or joint rates. */
  mode?: CommandMode;
  /** Target rates: `[θ̇, ẋ, ẏ]` (rad/s, m/s, m/s) or joint rates (rad/s), each within ±100. */
  rates?: [number, number, number];
  /** How the commanded rate moves to the target (default a step). */
  profile?: Profile;
}
"#;
