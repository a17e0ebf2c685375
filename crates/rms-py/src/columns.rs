//! Telemetry as columns: one NumPy array per column of `rmsim run`'s CSV, under the CSV's
//! names. The values are read back from the core's own CSV row ([`rms_core::csv::row`]),
//! whose numbers are the shortest text that reads back to the same bits: the columns
//! hold the very numbers of the CSV, in its order, with no second list of fields to keep
//! in step. Both come from the core's one column table, [`rms_core::csv::COLUMNS`],
//! which also gives each column's unit ([`columns`]).

use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rms_core::{Telemetry, csv};

/// The CSV's column names, in order.
pub fn names() -> Vec<&'static str> {
    csv::COLUMNS.iter().map(|c| c.name).collect()
}

/// Column-wise telemetry being collected, one vector per CSV column.
#[derive(Debug, Clone)]
pub struct Columns {
    values: Vec<Vec<f64>>,
}

impl Columns {
    /// Empty columns with room for `rows` samples.
    pub fn with_capacity(rows: usize) -> Self {
        Self { values: names().iter().map(|_| Vec::with_capacity(rows)).collect() }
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
            column.push(value);
        }
        Ok(())
    }

    /// `{column name: numpy.ndarray of float64}`.
    pub fn into_dict(self, py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
        let dict = PyDict::new(py);
        for (name, column) in names().into_iter().zip(self.values) {
            dict.set_item(name, column.into_pyarray(py))?;
        }
        Ok(dict)
    }
}

/// One sample as `{column name: float}`.
pub fn sample_dict<'py>(py: Python<'py>, s: &Telemetry) -> PyResult<Bound<'py, PyDict>> {
    let mut one = Columns::with_capacity(1);
    one.push(s).map_err(crate::internal)?;
    let dict = PyDict::new(py);
    for (name, column) in names().into_iter().zip(one.values) {
        dict.set_item(name, column.first().copied().unwrap_or(f64::NAN))?;
    }
    Ok(dict)
}

/// Every column as `{"name", "unit", "what"}`, in the CSV's order (`rmsim.columns()`).
#[pyfunction]
pub fn columns(py: Python<'_>) -> PyResult<Vec<Bound<'_, PyDict>>> {
    csv::COLUMNS
        .iter()
        .map(|c| {
            let d = PyDict::new(py);
            d.set_item("name", c.name)?;
            d.set_item("unit", c.unit)?;
            d.set_item("what", c.what)?;
            Ok(d)
        })
        .collect()
}
