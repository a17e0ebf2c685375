//! [`Simulation::linearize`]: the sampled closed loop at the run's present state
//! ([`crate::linear`] says how it is built and which rules it follows).

use super::{SimError, Simulation};
use crate::controller::{self, Desired, LoopState, Sensors};
use crate::linear::{LinearModel, OperatingPoint, PlantModel, Rules, SpringBranch, sampled};
use crate::plant::{Modes, PlantState, Sign};
use crate::rate_limit::resolve;
use crate::settings::{ControllerKind, TachFilterKind};
use nalgebra::{DMatrix, DVector, Vector3};

/// Sub-steps per sample of the sampled map under the schemes that converge to the exact one
/// (exponential, adaptive).
const EXACT_SUBSTEPS: u32 = 64;

/// Where each state sits in the model's state vector.
#[derive(Debug, Clone, Copy)]
struct Layout {
    /// Filter states per joint in use (2 for `H`, 1 for `H1`, 4 for `H2`).
    filter: usize,
    /// The Full model's RMS trim, with the motor angle and rate command it remembers.
    trim: bool,
}

impl Layout {
    fn of(settings: &crate::settings::ControlSettings) -> Self {
        Layout {
            filter: match settings.filter {
                TachFilterKind::H => 2,
                TachFilterKind::H1 => 1,
                TachFilterKind::H2 => 4,
            },
            trim: settings.full() && settings.controller == ControllerKind::Rms,
        }
    }

    fn plant_len(&self) -> usize {
        12 + 3 * self.filter
    }

    fn len(&self) -> usize {
        self.plant_len() + 3 + if self.trim { 9 } else { 0 } + 3
    }

    /// The states' names and the central-difference step of each (rad, rad/s, V…).
    fn names_and_steps(&self) -> (Vec<String>, Vec<f64>) {
        let mut names = Vec::new();
        let mut steps = Vec::new();
        let mut group = |stem: &str, step: f64| {
            for j in 1..=3 {
                names.push(format!("{stem}{j}"));
                steps.push(step);
            }
        };
        group("ql", 1e-7);
        group("qld", 1e-7);
        group("qm", 1e-4);
        group("qmd", 1e-4);
        for j in 1..=3 {
            for k in 0..self.filter {
                names.push(format!("filter{j}_{k}"));
                steps.push(1e-5);
            }
        }
        let mut group = |stem: &str, step: f64| {
            for j in 1..=3 {
                names.push(format!("{stem}{j}"));
                steps.push(step);
            }
        };
        group("z", 1e-4);
        if self.trim {
            group("trim", 1e-4);
            group("prev_qm", 1e-4);
            group("prev_qmd_des", 1e-4);
        }
        group("q_des", 1e-7);
        (names, steps)
    }

    fn pack_plant(&self, p: &PlantState, out: &mut Vec<f64>) {
        for v in [p.ql, p.qld, p.qm, p.qmd] {
            out.extend(v.iter());
        }
        for f in &p.filter {
            out.extend(&f[..self.filter]);
        }
    }

    fn unpack_plant(&self, v: &[f64], template: &PlantState) -> PlantState {
        let mut p = *template;
        let vec = |i: usize| Vector3::new(v[i], v[i + 1], v[i + 2]);
        (p.ql, p.qld, p.qm, p.qmd) = (vec(0), vec(3), vec(6), vec(9));
        for (j, f) in p.filter.iter_mut().enumerate() {
            f[..self.filter].copy_from_slice(&v[12 + j * self.filter..12 + (j + 1) * self.filter]);
        }
        p
    }

    fn pack(&self, p: &PlantState, l: &LoopState, q_des: &Vector3<f64>) -> Vec<f64> {
        let mut out = Vec::with_capacity(self.len());
        self.pack_plant(p, &mut out);
        out.extend(l.z.iter());
        if self.trim {
            for v in [l.trim, l.prev_qm, l.prev_qmd_des] {
                out.extend(v.iter());
            }
        }
        out.extend(q_des.iter());
        out
    }

    fn unpack(&self, v: &[f64], p: &PlantState, l: &LoopState) -> (PlantState, LoopState, Vector3<f64>) {
        let plant = self.unpack_plant(v, p);
        let vec = |i: usize| Vector3::new(v[i], v[i + 1], v[i + 2]);
        let mut i = self.plant_len();
        let mut ls = *l;
        ls.z = vec(i);
        i += 3;
        if self.trim {
            (ls.trim, ls.prev_qm, ls.prev_qmd_des) = (vec(i), vec(i + 3), vec(i + 6));
            i += 9;
        }
        (plant, ls, vec(i))
    }
}

/// The central-difference Jacobian of `f` at `x` with steps `steps`: `m × x.len()`.
fn jacobian(x: &[f64], steps: &[f64], m: usize, f: impl Fn(&[f64]) -> Vec<f64>) -> DMatrix<f64> {
    let mut out = DMatrix::zeros(m, x.len());
    let mut xp = x.to_vec();
    for (i, h) in steps.iter().enumerate() {
        xp[i] = x[i] + h;
        let up = f(&xp);
        xp[i] = x[i] - h;
        let down = f(&xp);
        xp[i] = x[i];
        for k in 0..m {
            out[(k, i)] = (up[k] - down[k]) / (2.0 * h);
        }
    }
    out
}

/// The step of the commanded rates' central differences, rad/s or m/s.
const RATE_STEP: f64 = 1e-6;

impl Simulation {
    /// The sampled closed loop linearized at the present state and commanded rates
    /// ([`crate::linear`]): `x[k+1] = A x[k] + B r[k]` in deviations, with the rules' choices
    /// in [`LinearModel::operating_point`]. Refused for observed link states and with the
    /// command governor on (neither is in the model yet).
    pub fn linearize(&self, rules: Rules) -> Result<LinearModel, SimError> {
        if self.state.observer.is_some() {
            return Err(SimError::Linearize(
                "a run on observed link states (the observer is not in the model)",
            ));
        }
        if self.state.settings.governor == crate::Governor::On {
            return Err(SimError::Linearize("a run with the command governor on (it is not in the model)"));
        }
        let settings = self.state.settings;
        let layout = Layout::of(&settings);
        let (names, steps) = layout.names_and_steps();
        let period = self.params.numerics.sample_period;
        let (p0, l0, q0) = (self.state.plant, self.state.loop_state, self.state.q_des);
        let x0 = layout.pack(&p0, &l0, &q0);
        let r0 = self.commanded(self.time());
        let at = self.resolved(&r0, &q0);
        let scale = at.cartesian_scale * at.joint_scale;
        let mut unlimited = self.params.rate_limits_for(settings.payload);
        for l in [&mut unlimited.x_dot, &mut unlimited.y_dot, &mut unlimited.v, &mut unlimited.theta_dot] {
            *l = f64::INFINITY;
        }
        unlimited.joint = f64::INFINITY;
        let mode = self.state.shaper.command.mode;
        // Held by stiction, a body is taken on its slip branch, where friction has no slope;
        // so does the controller's compensation of that friction (a banded `sat(v/band)`,
        // whose slope at rest would feed back as negative damping what the friction's jump
        // holds): with every motor (link) held, its band is taken as unbounded.
        // The command path with the rate limiter frozen at its scale, then the controller:
        // (state, commanded rates) => (held voltage, next loop state, next desired angles).
        let control = |params: &crate::params::Params, x: &[f64], r: &Vector3<f64>| {
            let (plant, mut ls, q_des) = layout.unpack(x, &p0, &l0);
            let rates = |q: &Vector3<f64>| {
                resolve(mode, r, q, &self.params.arm.lengths, &unlimited, &self.params.numerics).joint_rates
                    / scale
            };
            let qd = rates(&q_des);
            let qd_next = rates(&(q_des + qd * period));
            let desired = Desired { q: q_des, qd, qdd: (qd_next - qd) / period };
            let sensors: Sensors = self.sensors_of(&plant);
            let out =
                controller::sample(params, &settings, &self.derived.inertia, &sensors, &desired, &mut ls);
            (out.u_digital, ls, q_des + qd * period)
        };
        let (u0, _, _) = control(&self.derived.controller_params, &x0, &r0);
        // The plant's modes at the point, by the rules.
        let ctx0 = self.context(u0);
        let stage = ctx0.evaluate(&p0, None);
        // With every motor (link) held its band is taken as unbounded: the compensation is
        // zero at rest either way, so the point's voltage is the same.
        let mut controller_params = self.derived.controller_params.clone();
        if stage.modes.joints.iter().all(|m| m.motor == Sign::Zero) {
            controller_params.modified.motor_comp_band = f64::INFINITY;
        }
        if stage.modes.joints.iter().all(|m| m.link == Sign::Zero) {
            controller_params.modified.link_comp_band = f64::INFINITY;
        }
        let mut modes: Modes = stage.modes;
        let s = &self.derived.plant_params.servo;
        let delta = p0.gear_deflection(s.n);
        let mut stiffness = [0.0; 3];
        for (j, m) in modes.joints.iter_mut().enumerate() {
            let tangent = if m.beyond_backlash {
                s.k_g
            } else {
                2.0 * s.t_delta * delta[j].abs() / (s.backlash * s.backlash)
            };
            stiffness[j] = if rules.spring == SpringBranch::Engaged { s.k_g } else { tangent };
            if m.motor == Sign::Zero && !self.derived.faults.locked[j] {
                m.motor = Sign::Plus;
            }
            if m.link == Sign::Zero {
                m.link = Sign::Plus;
            }
        }
        let np = layout.plant_len();
        let plant_x0: Vec<f64> = x0[..np].to_vec();
        let rhs = |xp: &[f64], u: Vector3<f64>| {
            let p = layout.unpack_plant(xp, &p0);
            let rate = self.context(u).evaluate(&p, Some(&modes)).rate;
            let mut out = Vec::with_capacity(np);
            layout.pack_plant(&rate, &mut out);
            out
        };
        let mut ac = jacobian(&plant_x0, &steps[..np], np, |xp| rhs(xp, u0));
        // The mechanical plant alone, for the passivity of its torque port: no controller,
        // so no electrical loop (the torque is then the input).
        let mechanical = crate::settings::ControlSettings { controller: ControllerKind::Off, ..settings };
        let torque_rhs = |xm: &[f64]| {
            let mut full = plant_x0.clone();
            full[..12].copy_from_slice(&xm[..12]);
            let p = layout.unpack_plant(&full, &p0);
            let ctx = crate::plant::PlantContext { settings: &mechanical, ..self.context(u0) };
            let rate = ctx.evaluate(&p, Some(&modes)).rate;
            let mut out = Vec::with_capacity(np);
            layout.pack_plant(&rate, &mut out);
            out.truncate(12);
            out
        };
        let mut torque_a = jacobian(&plant_x0[..12], &steps[..12], 12, torque_rhs);
        let torque_b = DMatrix::from_fn(12, 3, |i, j| {
            if i == 9 + j && !self.derived.faults.locked[j] { 1.0 / s.jm } else { 0.0 }
        });
        // The angles' columns with the spring by the rules: differenced across the spring's
        // law, its `δ|δ|` inside the band gives a stiffness proportional to the step (a
        // different one for a link's step than for a motor's: a spring that is not
        // reciprocal), and the engaged branch is not where the state is. Nothing but the
        // spring reads a motor angle, so its column is the spring's, `∂τ_G/∂θm = k`: the
        // motor feels it (through the gear's efficiency in the Full model), the links get
        // `M⁻¹ N` of it. A link angle's column is differenced with its motor angle moved by
        // `N` times its step, `δ` unchanged (the mass matrix's change with the
        // configuration), less `N` times the motor angle's column. With every link held by
        // stiction the net torque on the links is zero at the point (friction holds what
        // drives them), so the configuration's change has nothing to act on: the slip
        // branch's Coulomb level, which the held modes would put there, would act through
        // the mass matrix's change as a stiffness that is not reciprocal.
        let links_held = stage.modes.joints.iter().all(|m| m.link == Sign::Zero);
        let m_inv = self
            .derived
            .plant_inertia
            .mass_matrix(&p0.ql)
            .try_inverse()
            .unwrap_or_else(nalgebra::Matrix3::zeros);
        let n_gear = s.n;
        let spring_columns = |m: &mut DMatrix<f64>, f: &dyn Fn(&[f64]) -> Vec<f64>| {
            for j in 0..3 {
                let k = stiffness[j];
                let felt = crate::spring::gear_torque_on_motor(
                    1.0,
                    modes.joints[j].forward_drive,
                    s,
                    settings.full(),
                );
                let mut motor = DMatrix::<f64>::zeros(m.nrows(), 1);
                if !self.derived.faults.locked[j] {
                    motor[9 + j] = -felt * k / s.jm;
                }
                for i in 0..3 {
                    motor[3 + i] = m_inv[(i, j)] * n_gear * k;
                }
                let h = steps[j];
                let moved = |sign: f64| {
                    let mut x = plant_x0.clone();
                    x[j] += sign * h;
                    x[6 + j] += sign * n_gear * h;
                    f(&x)
                };
                let (plus, minus) = (moved(1.0), moved(-1.0));
                for i in 0..m.nrows() {
                    let configuration = if links_held && (3..6).contains(&i) {
                        0.0
                    } else {
                        (plus[i] - minus[i]) / (2.0 * h)
                    };
                    m[(i, 6 + j)] = motor[i];
                    m[(i, j)] = configuration - n_gear * motor[i];
                }
            }
        };
        spring_columns(&mut ac, &|x: &[f64]| rhs(x, u0));
        spring_columns(&mut torque_a, &torque_rhs);
        let u0v = [u0[0], u0[1], u0[2]];
        let bc = jacobian(&u0v, &[1e-4; 3], np, |u| rhs(&plant_x0, Vector3::new(u[0], u[1], u[2])));
        // The sampled map of the scheme: the fixed one's sub-steps; the others converge to
        // the exact map, which sub-steps this fine are to about 1e-7 (Runge–Kutta's relative
        // error at the motor pole, `hλ ≈ −0.04`, is about 1e-9 a sub-step).
        let n = match self.params.numerics.scheme {
            crate::Scheme::Fixed => self.params.numerics.substeps_for(settings.fidelity),
            crate::Scheme::Exponential | crate::Scheme::Adaptive => EXACT_SUBSTEPS,
        };
        let (phi, gamma) = sampled(&ac, &bc, period / f64::from(n), n);
        // The sampled part: the voltage, the loop state after it, the desired angles after it.
        let nx = layout.len();
        let sampled_part = |x: &[f64], r: &Vector3<f64>| {
            let (u, ls, q_next) = control(&controller_params, x, r);
            let mut v: Vec<f64> = u.iter().copied().collect();
            let packed = layout.pack(&p0, &ls, &q_next);
            v.extend(&packed[np..]);
            v
        };
        let m = 3 + (nx - np);
        let gx = jacobian(&x0, &steps, m, |x| sampled_part(x, &r0));
        let r0v = [r0[0], r0[1], r0[2]];
        let gr = jacobian(&r0v, &[RATE_STEP; 3], m, |r| sampled_part(&x0, &Vector3::new(r[0], r[1], r[2])));
        let mut a = DMatrix::zeros(nx, nx);
        let mut b = DMatrix::zeros(nx, 3);
        let select = DMatrix::from_fn(np, nx, |i, k| if i == k { 1.0 } else { 0.0 });
        let plant_rows = &phi * select + &gamma * gx.rows(0, 3);
        a.view_mut((0, 0), (np, nx)).copy_from(&plant_rows);
        a.view_mut((np, 0), (nx - np, nx)).copy_from(&gx.rows(3, nx - np));
        b.view_mut((0, 0), (np, 3)).copy_from(&(&gamma * gr.rows(0, 3)));
        b.view_mut((np, 0), (nx - np, 3)).copy_from(&gr.rows(3, nx - np));
        // Outputs at the sample's start: end-effector rates J(θℓ) θ̇ℓ, link and motor rates.
        let lengths = self.params.arm.lengths;
        let output = |x: &[f64]| {
            let p = layout.unpack_plant(x, &p0);
            let ee = crate::kinematics::jacobian(&p.ql, &lengths) * p.qld;
            ee.iter().chain(p.qld.iter()).chain(p.qmd.iter()).copied().collect::<Vec<f64>>()
        };
        let c = jacobian(&x0, &steps, 9, output);
        let axes = match mode {
            crate::command::CommandMode::Cartesian => ["theta_dot_cmd", "x_dot_cmd", "y_dot_cmd"],
            crate::command::CommandMode::Joint => ["joint1_cmd", "joint2_cmd", "joint3_cmd"],
        };
        let outputs = ["theta_dot", "x_dot", "y_dot", "qld1", "qld2", "qld3", "qmd1", "qmd2", "qmd3"];
        let mut voltage_input = DMatrix::zeros(nx, 3);
        voltage_input.view_mut((0, 0), (np, 3)).copy_from(&gamma);
        Ok(LinearModel {
            a,
            b,
            voltage_gain: gx.rows(0, 3).into_owned(),
            voltage_input,
            c,
            d: DMatrix::zeros(9, 3),
            dt: period,
            states: names,
            inputs: axes.map(String::from).to_vec(),
            outputs: outputs.map(String::from).to_vec(),
            operating_point: OperatingPoint {
                t: self.time(),
                gear_deflection: [delta[0], delta[1], delta[2]],
                stiffness,
                spring: rules.spring,
                motor_stuck: std::array::from_fn(|j| stage.modes.joints[j].motor == Sign::Zero),
                link_stuck: std::array::from_fn(|j| stage.modes.joints[j].link == Sign::Zero),
                torque_saturated: stage.out.torque_saturated,
                rate_scale: scale,
                command: [r0[0], r0[1], r0[2]],
            },
            plant: PlantModel { a: ac, b: bc, torque_a, torque_b, substeps: n },
        })
    }
}

impl Simulation {
    /// The model of `scenario`'s run under `params` at `at` s ([`Simulation::linearize`]): the
    /// state at the first sample at or after that time, frozen there with what is in force
    /// before that sample's own events (at 0: before the scenario's command, at rest). `at`
    /// must lie within the scenario's duration; a run that stops before is refused with its
    /// reason.
    pub fn linearized_at(
        params: crate::params::Params,
        scenario: &crate::scenario::Scenario,
        at: f64,
        rules: Rules,
    ) -> Result<LinearModel, SimError> {
        crate::range::Range::new(0.0, scenario.duration, "s")
            .check("at", at)
            .map_err(crate::invalid::Invalid::range("linearization"))?;
        let mut sim = Simulation::new(params, scenario)?;
        let period = sim.params().numerics.sample_period;
        let samples = (at / period - 1e-9).ceil().max(0.0) as u64;
        for _ in 0..samples {
            sim.step_sample()?;
        }
        sim.linearize(rules)
    }

    /// The model at the present state under other `settings` (a gain set edited, the other
    /// controller): the settings switched to as a settings event at this sample switches
    /// them (the loop restarted for another controller, the filter's state for another
    /// filter), then [`Simulation::linearize`]. The run itself is not touched.
    pub fn linearize_under(
        &self,
        settings: crate::settings::ControlSettings,
        rules: Rules,
    ) -> Result<LinearModel, SimError> {
        let mut sim = self.clone();
        sim.set_settings(settings)?;
        sim.apply_due_events();
        sim.linearize(rules)
    }

    /// The state as [`Simulation::linearize`]'s model orders it: the names and values (rad,
    /// rad/s, V…), for comparing the model with the nonlinear one-sample map.
    pub fn linear_state(&self) -> (Vec<String>, DVector<f64>) {
        let layout = Layout::of(&self.state.settings);
        let (names, _) = layout.names_and_steps();
        (names, DVector::from_vec(layout.pack(&self.state.plant, &self.state.loop_state, &self.state.q_des)))
    }

    /// Replaces the state's numbers that [`Simulation::linear_state`] gives with `x` (the
    /// rest of the state kept); refused unless `x` has their number and is finite.
    pub fn set_linear_state(&mut self, x: &DVector<f64>) -> Result<(), SimError> {
        let layout = Layout::of(&self.state.settings);
        if x.len() != layout.len() || x.iter().any(|v| !v.is_finite()) {
            return Err(SimError::Linearize("a state vector of the wrong length or with non-finite numbers"));
        }
        let (plant, ls, q_des) = layout.unpack(x.as_slice(), &self.state.plant, &self.state.loop_state);
        (self.state.plant, self.state.loop_state, self.state.q_des) = (plant, ls, q_des);
        self.latest = self.preview();
        Ok(())
    }
}
