//! Telemetry as columns: one `Float64Array` per column of `rmsim run`'s CSV, under the
//! CSV's names. The values are read back from the core's own CSV row
//! ([`rms_core::csv::row`]), whose numbers are the shortest text that reads back to the
//! same bits: the columns hold the very numbers of the CSV, in its order, with no second
//! list of fields to keep in step.

use js_sys::{Float64Array, Object, Reflect};
use rms_core::{Telemetry, csv};
use wasm_bindgen::JsValue;

/// The CSV's column names, in order.
pub fn names() -> impl Iterator<Item = &'static str> {
    csv::COLUMNS.iter().map(|c| c.name)
}

/// Column-wise telemetry being collected, one vector per CSV column.
#[derive(Debug, Clone)]
pub struct Columns {
    values: Vec<Vec<f64>>,
}

impl Columns {
    /// Empty columns with room for `rows` samples; an error naming the memory needed when
    /// WebAssembly's memory cannot hold them (rather than an abort midway through a run).
    pub fn with_capacity(rows: usize) -> Result<Self, String> {
        let mut values: Vec<Vec<f64>> = names().map(|_| Vec::new()).collect();
        let bytes = (rows as f64) * (values.len() as f64) * 8.0;
        for column in &mut values {
            column.try_reserve_exact(rows).map_err(|_| {
                let mib = bytes / (1024.0 * 1024.0);
                format!(
                    "{rows} samples of telemetry need {mib:.0} MiB, more than this WebAssembly memory holds: \
                     step fewer samples at a time"
                )
            })?;
        }
        Ok(Self { values })
    }

    /// Appends one sample: the numbers of its CSV row.
    pub fn push(&mut self, s: &Telemetry) -> Result<(), String> {
        let values = csv::values(s);
        if values.len() != self.values.len() {
            return Err(format!(
                "a telemetry row has {} fields for {} columns",
                values.len(),
                self.values.len()
            ));
        }
        for (column, value) in self.values.iter_mut().zip(values) {
            column.try_reserve(1).map_err(|_| "no memory left for the telemetry".to_string())?;
            column.push(value);
        }
        Ok(())
    }

    /// `{column name: Float64Array}`, the `Telemetry` of the TypeScript types.
    pub fn into_object(self) -> Result<Object, JsValue> {
        let object = Object::new();
        for (name, column) in names().zip(self.values) {
            Reflect::set(&object, &JsValue::from_str(name), &Float64Array::from(column.as_slice()))?;
        }
        Ok(object)
    }
}
