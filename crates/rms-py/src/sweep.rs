//! The gain grid of `rmsim sweep` ([`rms_core::sweep::Grid`]) for Python: built from the
//! same arguments with the same messages, its cells run in any order and on any machine
//! (Ray ships the grid as JSON), each cell's result as the CSV row `rmsim sweep` writes.

use crate::input::{Refused, inputs, load_params, load_scenario, value_error};
use crate::{internal, no_panic};
use pyo3::prelude::*;
use rms_core::sweep::{self, GainAxis};

/// A sweep over two of the modified controller's gains or its model's factors: `Grid(scenario,
/// x, y, log_x=False, log_y=False, params=None)` with axes `"NAME=LO:HI:N"` as `rmsim sweep
/// --x/--y` takes them (NAME a gain, kp_link, kv_link, kp_motor, kv_motor, or a factor of the
/// controller's model, mass, spring, backlash, link_friction, motor_friction; N up to 64).
/// Cells are numbered row by row, `k = j * nx + i` for x value `i` and y value `j`.
#[pyclass(module = "rmsim._core", frozen)]
pub struct Grid {
    grid: sweep::Grid,
}

#[pymethods]
impl Grid {
    /// Builds and checks the grid; raises `ValueError` with `rmsim sweep`'s message.
    #[new]
    #[pyo3(signature = (scenario, x, y, log_x=false, log_y=false, params=None))]
    fn new(
        scenario: &Bound<'_, PyAny>,
        x: &str,
        y: &str,
        log_x: bool,
        log_y: bool,
        params: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let (scenario, params) = inputs(scenario, params)?;
        no_panic(|| {
            let built = (|| {
                let scenario = load_scenario(&scenario)?;
                let params = load_params(params.as_ref())?;
                let x = GainAxis::parse(x, log_x).map_err(|e| e.to_string())?;
                let y = GainAxis::parse(y, log_y).map_err(|e| e.to_string())?;
                Ok::<_, Refused>(sweep::Grid::new(scenario, params, x, y).map_err(|e| e.flagged())?)
            })();
            Ok(Self { grid: built? })
        })
    }

    /// A grid from [`Grid::to_json`]'s text, checked as the constructor checks.
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        no_panic(|| {
            let grid: sweep::Grid = rms_core::json::from_str(text).map_err(value_error)?;
            grid.validate().map_err(value_error)?;
            Ok(Self { grid })
        })
    }

    /// The grid as JSON text (scenario, parameters, both axes' values).
    fn to_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.grid).map_err(internal)
    }

    /// The number of cells.
    fn __len__(&self) -> usize {
        self.grid.len()
    }

    /// The x axis's gain name.
    #[getter]
    fn x_gain(&self) -> String {
        self.grid.x.gain.clone()
    }

    /// The y axis's gain name.
    #[getter]
    fn y_gain(&self) -> String {
        self.grid.y.gain.clone()
    }

    /// The x axis's values (the gain's unit: 1/s² for `kp_*`, 1/s for `kv_*`).
    #[getter]
    fn x_values(&self) -> Vec<f64> {
        self.grid.x.values.clone()
    }

    /// The y axis's values.
    #[getter]
    fn y_values(&self) -> Vec<f64> {
        self.grid.y.values.clone()
    }

    /// The CSV header of `rmsim sweep`: the two gains, the measures, `stopped`.
    #[getter]
    fn header(&self) -> String {
        self.grid.csv_header()
    }

    /// Runs the cells `ks` (each `< len(grid)`) on `threads` threads (the GIL released)
    /// and returns their CSV rows in the order of `ks`, as `rmsim sweep` writes them.
    #[pyo3(signature = (ks, threads=1))]
    fn rows(&self, py: Python<'_>, ks: Vec<usize>, threads: usize) -> PyResult<Vec<String>> {
        if let Some(k) = ks.iter().find(|k| **k >= self.grid.len()) {
            return Err(value_error(format!("cell {k} is beyond the grid's {} cells", self.grid.len())));
        }
        let threads = threads.clamp(1, ks.len().max(1));
        let grid = &self.grid;
        py.detach(|| {
            no_panic(|| {
                let chunk = ks.len().div_ceil(threads).max(1);
                let results: Vec<std::thread::Result<Result<Vec<String>, String>>> =
                    std::thread::scope(|s| {
                        let handles: Vec<_> = ks
                            .chunks(chunk)
                            .map(|part| {
                                s.spawn(move || {
                                    part.iter()
                                        .map(|&k| grid.run(k).map(|c| c.csv_row()).map_err(|e| e.to_string()))
                                        .collect()
                                })
                            })
                            .collect();
                        handles.into_iter().map(|h| h.join()).collect()
                    });
                let mut out = Vec::with_capacity(ks.len());
                for part in results {
                    out.extend(part.map_err(|_| internal("a sweep thread panicked"))?.map_err(value_error)?);
                }
                Ok(out)
            })
        })
    }
}
