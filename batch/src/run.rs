//! One case: an instance pair, instantiate to free, in `python/cosim.py`'s `closed_loop` order.

use crate::job::{Case, Job, Wiring};
use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common, InstanceCS};
use fmi::fmi2::schema::ScalarVariableElement;
use fmi::fmi2::{Fmi2Error, Fmi2Res};
use fmi::traits::FmiImport;
use std::collections::HashMap;
use std::time::{Duration, Instant};

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Kind {
    Real,
    Integer,
    Other,
}

/// An archive, unpacked once for the whole batch, with its variables by name.
pub struct Model {
    import: Fmi2Import,
    /// "plant" or "controller": the instance name, as closed_loop names them
    name: &'static str,
    vars: HashMap<String, (u32, Kind)>,
}

impl Model {
    fn load(path: &std::path::Path, name: &'static str) -> Result<Model, String> {
        let import: Fmi2Import = fmi::import::from_path(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let vars = import
            .model_description()
            .get_model_variables()
            .map(|v| {
                let kind = match v.elem {
                    ScalarVariableElement::Real(_) => Kind::Real,
                    ScalarVariableElement::Integer(_) => Kind::Integer,
                    _ => Kind::Other,
                };
                (v.name.clone(), (v.value_reference, kind))
            })
            .collect();
        Ok(Model { import, name, vars })
    }

    fn var(&self, name: &str) -> Result<(u32, Kind), String> {
        self.vars.get(name).copied().ok_or_else(|| format!("the {} has no variable {name:?}", self.name))
    }

    /// The value references of `names`, each of `kind`.
    fn vrs(&self, names: &[String], kind: Kind) -> Result<Vec<u32>, String> {
        names
            .iter()
            .map(|n| match self.var(n)? {
                (vr, k) if k == kind => Ok(vr),
                (_, k) => Err(format!("the {}'s {n:?} is {k:?}, not {kind:?}", self.name)),
            })
            .collect()
    }

    /// Start values by name: a Real is set with SetReal, an Integer (the value integral) with
    /// SetInteger, as closed_loop's `set_start` does.
    fn starts(&self, values: &[(String, f64)]) -> Result<Starts, String> {
        let mut s = Starts::default();
        for (n, x) in values {
            match self.var(n)? {
                (vr, Kind::Real) => s.real.push((vr, *x)),
                (vr, Kind::Integer) if x.fract() == 0.0 && x.abs() <= i32::MAX as f64 => s.integer.push((vr, *x as i32)),
                (_, Kind::Integer) => return Err(format!("the {}'s {n:?} is an Integer, and {x} is not one", self.name)),
                (_, Kind::Other) => return Err(format!("the {}'s {n:?} is neither Real nor Integer", self.name)),
            }
        }
        Ok(s)
    }
}

#[derive(Default)]
struct Starts {
    real: Vec<(u32, f64)>,
    integer: Vec<(u32, i32)>,
}

/// The value references of a job's wiring, resolved once.
struct Refs {
    p2c_out: Vec<u32>,
    p2c_in: Vec<u32>,
    c2p_out: Vec<u32>,
    /// the controller's outputs' inputs on the plant, then the disturbance inputs
    to_plant: Vec<u32>,
    rec_p: Vec<u32>,
    rec_c: Vec<u32>,
    rec_ci: Vec<u32>,
}

impl Refs {
    /// Columns of a record row (Batch::cols).
    fn cols(&self) -> usize {
        1 + self.rec_p.len() + self.rec_c.len() + self.rec_ci.len()
    }
}

/// The two archives and the wiring, shared by every worker thread.
pub struct Batch {
    plant: Model,
    ctrl: Model,
    refs: Refs,
    /// the cases' start values, resolved and checked before any case runs
    starts: Vec<(Starts, Starts)>,
}

/// How a case went (its records are in the worker's buffer, row-major, `cols` per row): why an
/// FMU refused it, if one did, and where its time went.
pub struct Outcome {
    pub error: Option<String>,
    /// time inside the FMUs' functions (instantiate to free)
    pub fmu: Duration,
    /// the whole case in its worker, instantiate to free
    pub total: Duration,
}

impl Batch {
    pub fn load(job: &Job) -> Result<Batch, String> {
        let plant = Model::load(&job.plant, "plant")?;
        let ctrl = Model::load(&job.controller, "controller")?;
        let w: &Wiring = &job.wiring;
        let mut to_plant = plant.vrs(&w.controller_to_plant, Kind::Real)?;
        to_plant.extend(plant.vrs(&w.disturbance_inputs, Kind::Real)?);
        let refs = Refs {
            p2c_out: plant.vrs(&w.plant_to_controller, Kind::Real)?,
            p2c_in: ctrl.vrs(&w.plant_to_controller, Kind::Real)?,
            c2p_out: ctrl.vrs(&w.controller_to_plant, Kind::Real)?,
            to_plant,
            rec_p: plant.vrs(&w.plant_record, Kind::Real)?,
            rec_c: ctrl.vrs(&w.controller_record, Kind::Real)?,
            rec_ci: ctrl.vrs(&w.controller_record_int, Kind::Integer)?,
        };
        let starts = job
            .cases
            .iter()
            .enumerate()
            .map(|(i, c)| {
                let starts = (plant.starts(&c.plant_start), ctrl.starts(&c.controller_start));
                match starts {
                    (Ok(p), Ok(c)) => Ok((p, c)),
                    (Err(e), _) | (_, Err(e)) => Err(format!("case {i}'s start values: {e}")),
                }
            })
            .collect::<Result<Vec<_>, String>>()?;
        Ok(Batch { plant, ctrl, refs, starts })
    }

    /// Columns of a record row: time, the plant's record, the controller's Real and Integer ones.
    pub fn cols(&self) -> usize {
        self.refs.cols()
    }

    /// Runs case `index` into `rows` (a worker's buffer, reused from case to case; empty if the
    /// case fails). Any status above Warning ends the case with that call named, as fmpy raises.
    pub fn run(&self, index: usize, case: &Case, rows: &mut Vec<f64>) -> Outcome {
        crate::capture::clear();
        let started = Instant::now();
        let mut fmu = Duration::ZERO;
        let error = self.run_into(index, case, rows, &mut fmu).err().map(|e| {
            let log = crate::capture::recent();
            if log.is_empty() { e } else { format!("{e} (FMU log: {log})") }
        });
        if error.is_some() {
            rows.clear();
        }
        Outcome { error, fmu, total: started.elapsed() }
    }

    fn run_into(&self, index: usize, case: &Case, rows: &mut Vec<f64>, fmu: &mut Duration) -> Result<(), String> {
        let (plant_starts, ctrl_starts) = &self.starts[index];
        let (plant, ctrl) = timed(fmu, || {
            (self.plant.import.instantiate_cs(self.plant.name, false, false),
             self.ctrl.import.instantiate_cs(self.ctrl.name, false, false))
        });
        let plant = plant.map_err(|e| format!("fmi2Instantiate of the plant: {e}"))?;
        let ctrl = ctrl.map_err(|e| format!("fmi2Instantiate of the controller: {e}"))?;
        let mut pair = Pair { plant, ctrl };
        let run = timed(fmu, || pair.initialize(case, plant_starts, ctrl_starts, &self.refs))
            .and_then(|()| pair.steps(case, &self.refs, rows, fmu));
        // closed_loop's `finally`: each unit terminated and freed, the plant first, whatever
        // the run said; a refusal of fmi2Terminate after a good run is the run's error
        let closed = timed(fmu, || pair.close());
        run.and(closed)
    }
}

/// `f()`, its time added to `clock`.
fn timed<T>(clock: &mut Duration, f: impl FnOnce() -> T) -> T {
    let started = Instant::now();
    let out = f();
    *clock += started.elapsed();
    out
}

/// A status above Warning as the error of `function` on `instance` at `t`.
fn call(function: &str, instance: &str, t: f64, status: Result<Fmi2Res, Fmi2Error>) -> Result<(), String> {
    status.map(|_| ()).map_err(|e| format!("{function} of the {instance} at t = {t}: {e}"))
}

/// A case's two instances.
struct Pair {
    plant: InstanceCS,
    ctrl: InstanceCS,
}

impl Pair {
    /// closed_loop's initialization: per unit setup, starts, enter; then the plant's outputs to
    /// the controller, the controller's to the plant; then exit, plant first.
    fn initialize(&mut self, case: &Case, ps: &Starts, cs: &Starts, r: &Refs) -> Result<(), String> {
        for (inst, starts, name) in [(&mut self.plant, ps, "plant"), (&mut self.ctrl, cs, "controller")] {
            call("fmi2SetupExperiment", name, 0.0, inst.setup_experiment(None, 0.0, Some(case.stop_time)))?;
            for (vr, x) in &starts.real {
                call("fmi2SetReal", name, 0.0, inst.set_real(&[*vr], &[*x]))?;
            }
            for (vr, x) in &starts.integer {
                call("fmi2SetInteger", name, 0.0, inst.set_integer(&[*vr], &[*x]))?;
            }
            call("fmi2EnterInitializationMode", name, 0.0, inst.enter_initialization_mode())?;
        }
        let mut x = vec![0.0; r.p2c_out.len()];
        call("fmi2GetReal", "plant", 0.0, self.plant.get_real(&r.p2c_out, &mut x))?;
        call("fmi2SetReal", "controller", 0.0, self.ctrl.set_real(&r.p2c_in, &x))?;
        let mut u = vec![0.0; r.c2p_out.len()];
        call("fmi2GetReal", "controller", 0.0, self.ctrl.get_real(&r.c2p_out, &mut u))?;
        call("fmi2SetReal", "plant", 0.0, self.plant.set_real(&r.to_plant[..u.len()], &u))?;
        call("fmi2ExitInitializationMode", "plant", 0.0, self.plant.exit_initialization_mode())?;
        call("fmi2ExitInitializationMode", "controller", 0.0, self.ctrl.exit_initialization_mode())
    }

    /// closed_loop's loop: at each communication point t = i h, the plant's record, its wired
    /// part to the controller, the controller's record, its torques (and the disturbances at t)
    /// to the plant, the controller's Integer record; then doStep, plant first, but after the
    /// last point.
    ///
    /// The loop is timed as FMU time as a whole: the master's own work is done before it (the
    /// disturbances at every point) and after it (the Integer record to f64); inside it, between
    /// the FMU calls, only the five plant inputs are copied into one buffer per point, a few
    /// nanoseconds of the microseconds a point takes in the FMUs (docs/performance.md).
    fn steps(&mut self, case: &Case, r: &Refs, rows: &mut Vec<f64>, fmu: &mut Duration) -> Result<(), String> {
        let n = case.steps();
        let (np, nc, ni) = (r.rec_p.len(), r.rec_c.len(), r.rec_ci.len());
        let cols = r.cols();
        let (k, m) = (r.p2c_in.len(), r.c2p_out.len());
        // every element is written below: a buffer reused from the last case is not cleared
        rows.resize((n + 1) * cols, 0.0);
        let nd = r.to_plant.len() - m;
        let sinusoids = case.sinusoids.as_deref().unwrap_or(&[]);
        let set = m + sinusoids.len().min(nd);
        let mut d = vec![0.0; (n + 1) * nd];
        let mut ints = vec![0i32; (n + 1) * ni];
        for (i, row) in rows.chunks_exact_mut(cols).enumerate() {
            let t = i as f64 * case.step;
            row[0] = t;
            for (d, s) in d[i * nd..(i + 1) * nd].iter_mut().zip(sinusoids) {
                *d = s.at(t);
            }
        }
        let mut to_plant = vec![0.0; r.to_plant.len()];
        timed(fmu, || {
            for (i, row) in rows.chunks_exact_mut(cols).enumerate() {
                let t = row[0];
                let (xp, xc) = row[1..1 + np + nc].split_at_mut(np);
                call("fmi2GetReal", "plant", t, self.plant.get_real(&r.rec_p, xp))?;
                call("fmi2SetReal", "controller", t, self.ctrl.set_real(&r.p2c_in, &xp[..k]))?;
                call("fmi2GetReal", "controller", t, self.ctrl.get_real(&r.rec_c, xc))?;
                to_plant[..m].copy_from_slice(&xc[..m]);
                to_plant[m..set].copy_from_slice(&d[i * nd..i * nd + set - m]);
                call("fmi2SetReal", "plant", t, self.plant.set_real(&r.to_plant[..set], &to_plant[..set]))?;
                call("fmi2GetInteger", "controller", t, self.ctrl.get_integer(&r.rec_ci, &mut ints[i * ni..(i + 1) * ni]))?;
                if i < n {
                    call("fmi2DoStep", "plant", t, self.plant.do_step(t, case.step, true))?;
                    call("fmi2DoStep", "controller", t, self.ctrl.do_step(t, case.step, true))?;
                }
            }
            Ok::<(), String>(())
        })?;
        for (i, row) in rows.chunks_exact_mut(cols).enumerate() {
            for (x, v) in row[1 + np + nc..].iter_mut().zip(&ints[i * ni..(i + 1) * ni]) {
                *x = f64::from(*v);
            }
        }
        Ok(())
    }

    /// Terminates and frees the plant, then the controller, as closed_loop's Unit.close does.
    fn close(self) -> Result<(), String> {
        let Pair { mut plant, mut ctrl } = self;
        let p = plant.terminate().map(|_| ()).map_err(|e| format!("fmi2Terminate of the plant: {e}"));
        drop(plant); // fmi2FreeInstance
        let c = ctrl.terminate().map(|_| ()).map_err(|e| format!("fmi2Terminate of the controller: {e}"));
        drop(ctrl);
        p.and(c)
    }
}
