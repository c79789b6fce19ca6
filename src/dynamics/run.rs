//! One drive level of any contact model: the model as the integrator sees it
//! ([`ContactModel`]), the run's numerical settings and their limits, the integration from the
//! static equilibrium with decoupling tracking, and (in `damping_search`) the bisection of the
//! automatic dampings.

use std::cell::Cell;
use std::sync::Arc;

use super::controller::actuator::{Actuation, GroundForceLoop};
use super::controller::{ControlReport, ControlSpec, PhaseReference};
use super::force_series::{ForceSample, ForceSeries};
use super::integrator::{Rk4, System, offset};
use super::sweep::{Drive, Sweep};
use crate::error::{Error, Result};
use crate::monitor::Monitor;
use unit_sweep::UnitSweep;

/// Integration steps per output sample used when a scenario does not say
/// (docs/model.md#winkler-multispring: the step must be well below the shortest period; see
/// docs/dynamics.md for the step study).
pub const DEFAULT_STEPS_PER_SAMPLE: usize = 2;
/// Valid requested integration steps per output sample (a stiff model may take more, up to
/// [`MAX_STEPS_PER_SAMPLE`]).
pub const STEPS_PER_SAMPLE_RANGE: [usize; 2] = [1, 64];

/// Valid base-plate masses M, in kg.
pub const PLATE_MASS_RANGE_KG: [f64; 2] = [100.0, 10_000.0];
/// Valid reaction masses, in kg (a vibrator's reaction mass is a few tonnes). The dynamic
/// models leave it out; the synthetic records and their analysis use it (`records`).
pub const REACTION_MASS_RANGE_KG: [f64; 2] = [100.0, 100_000.0];

/// Samples between two cancel checks (a few ms of work for the largest models).
const CHECK_EVERY_SAMPLES: usize = 256;

/// Largest |λ| h an RK4 step h may take on the model's fastest rate λ: RK4 is stable to about
/// 2.8 on the real and the imaginary axis, and this margin keeps the fastest mode accurate.
const MAX_RATE_TIMES_STEP: f64 = 2.0;
/// Most RK4 steps per output sample taken to follow a stiff model; a model that needs more is
/// refused with an explanation.
pub const MAX_STEPS_PER_SAMPLE: usize = 1024;

/// The contact state of the plate at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// Total contact force on the plate, in N (≥ 0; 0 when fully decoupled).
    pub force_n: f64,
    /// How far the plate is clear of the nearest contact point, in m: positive when it has
    /// lost contact everywhere, ≤ 0 (an overlap) while something touches.
    pub separation_m: f64,
}

/// A base plate standing on contact springs: the part of a model the integrator needs.
pub trait ContactModel: Sync {
    /// Number of states; the first two are the plate displacement x (m, down positive) and
    /// velocity ẋ (m/s).
    fn dimension(&self) -> usize;
    /// The static equilibrium under the hold-down force (the initial state).
    fn static_state(&self) -> Vec<f64>;
    /// Write the state derivative under a driving force F_d (N) into `rate`.
    fn rate(&self, drive_force_n: f64, state: &[f64], rate: &mut [f64]);
    /// The contact force and separation of a state.
    fn contact(&self, state: &[f64]) -> Contact;
    /// [`ContactModel::rate`] and [`ContactModel::contact`] of one state together (a model
    /// may take both from one pass over its contacts, with the same sums).
    fn rate_and_contact(&self, drive_force_n: f64, state: &[f64], rate: &mut [f64]) -> Contact {
        self.rate(drive_force_n, state, rate);
        self.contact(state)
    }
    /// The rate at the RK4 stage state y + a k ([`System::stage_rate`]; `stage` has room for
    /// it, which a model that forms it inside its own rate loop leaves unused).
    fn stage_rate(
        &self,
        drive_force_n: f64,
        state: &[f64],
        a: f64,
        k: &[f64],
        stage: &mut [f64],
        rate: &mut [f64],
    ) {
        offset(stage, state, a, k);
        self.rate(drive_force_n, stage, rate);
    }
    /// Static hold-down force F_s in N.
    fn static_force_n(&self) -> f64;
    /// An estimate from above of the fastest rate of the linearised model with every contact
    /// closed, max |λ| in 1/s (stiffness and damping, by rows: damping / mass + √(stiffness /
    /// mass)): the integrator shortens its step to follow it.
    fn fastest_rate_per_s(&self) -> f64;
    /// The recorded forces and body motions of a state whose derivative under the driving
    /// force F_d (N) is `rate` (docs/model.md#forces).
    fn force_sample(&self, drive_force_n: f64, state: &[f64], rate: &[f64]) -> ForceSample;
    /// The total driving force on the reaction mass, −M_r ẍ_r in N, of a state whose
    /// derivative is `rate`; `None` for a model without one (the ground-force controller's
    /// phase reference, docs/model.md#the-ground-force-controller).
    fn reaction_force_n(&self, _state: &[f64], _rate: &[f64]) -> Option<f64> {
        None
    }
}

/// A model under a drive: the ODE system ẏ = f(t, y) the integrator steps; under ground-force
/// control the actuator's command held over the present sample interval.
struct Driven<'a, M: ContactModel> {
    model: &'a M,
    drive: &'a Drive,
    actuation: Option<Actuation>,
    /// The last force computed, (t in s, F in N): RK4 asks for the force twice at t + h/2 and
    /// again at the next step's start, t + h, and each costs a sine (NaN: none yet).
    last_force: Cell<(f64, f64)>,
    /// The open-loop drive's unit sweep at the times asked, shared with the other levels
    /// (`run/unit_sweep.rs`), and the entry due next.
    unit_sweep: Option<(Arc<UnitSweep>, Cell<usize>)>,
}

impl<'a, M: ContactModel> Driven<'a, M> {
    fn new(
        model: &'a M,
        drive: &'a Drive,
        actuation: Option<Actuation>,
        steps_per_sample: usize,
    ) -> Self {
        let unit_sweep = actuation
            .is_none()
            .then(|| UnitSweep::shared(drive.sweep(), steps_per_sample))
            .flatten()
            .map(|table| (table, Cell::new(0)));
        Driven {
            model,
            drive,
            actuation,
            last_force: Cell::new((f64::NAN, 0.0)),
            unit_sweep,
        }
    }

    /// The actuator force at `t_s`, in N.
    fn force_n(&self, t_s: f64) -> f64 {
        let (last_t_s, last_n) = self.last_force.get();
        if t_s == last_t_s {
            return last_n;
        }
        let force_n = match &self.actuation {
            None => self.open_loop_force_n(t_s),
            Some(a) => a.force_n(self.drive.sweep(), t_s),
        };
        self.last_force.set((t_s, force_n));
        force_n
    }

    /// L · F_max · s(t), with s(t) from the shared table when it holds `t_s` next (always, in
    /// the order `integrate` asks; the unit tests fail on any other).
    fn open_loop_force_n(&self, t_s: f64) -> f64 {
        let Some((table, next)) = &self.unit_sweep else {
            return self.drive.force_n(t_s);
        };
        match table.at(next.get(), t_s) {
            Some(unit) => {
                next.set(next.get() + 1);
                self.drive.force_of_unit_n(unit)
            }
            None => {
                #[cfg(test)]
                panic!(
                    "drive asked at t = {t_s} s, not the shared table's entry {}",
                    next.get()
                );
                #[cfg(not(test))]
                self.drive.force_n(t_s)
            }
        }
    }

    /// Hold the controller's new command from here on.
    fn set_actuation(&mut self, actuation: Actuation) {
        self.actuation = Some(actuation);
        self.last_force.set((f64::NAN, 0.0));
    }
}

impl<M: ContactModel> System for Driven<'_, M> {
    fn dimension(&self) -> usize {
        self.model.dimension()
    }

    fn rate(&self, t_s: f64, state: &[f64], rate: &mut [f64]) {
        self.model.rate(self.force_n(t_s), state, rate);
    }

    fn stage_rate(
        &self,
        t_s: f64,
        state: &[f64],
        a: f64,
        k: &[f64],
        stage: &mut [f64],
        rate: &mut [f64],
    ) {
        self.model
            .stage_rate(self.force_n(t_s), state, a, k, stage, rate);
    }
}

/// Numerical settings of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunOptions {
    /// RK4 steps per output sample: the step is 1 / (sample rate × this).
    pub steps_per_sample: usize,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            steps_per_sample: DEFAULT_STEPS_PER_SAMPLE,
        }
    }
}

impl RunOptions {
    /// Check the settings: steps per sample inside [`STEPS_PER_SAMPLE_RANGE`].
    pub fn validate(&self) -> Result<()> {
        let [low, high] = STEPS_PER_SAMPLE_RANGE;
        if !(low..=high).contains(&self.steps_per_sample) {
            return Err(Error::invalid(
                "model.integration_steps_per_sample",
                self.steps_per_sample,
                &format!("a whole number from {low} to {high}"),
            ));
        }
        Ok(())
    }

    /// The RK4 step for a sweep, in s (a stiff model may need a shorter one: see
    /// [`RunOptions::steps_for`]).
    pub fn step_s(&self, sweep: &Sweep) -> f64 {
        sweep.sample_interval_s() / self.steps_per_sample as f64
    }

    /// Steps per sample for `model` on `sweep`: the requested number, or more where the model's
    /// fastest rate needs a shorter step to stay stable (a very stiff soil under a light
    /// plate, or a strong damper). Refused beyond [`MAX_STEPS_PER_SAMPLE`].
    pub fn steps_for<M: ContactModel>(&self, model: &M, sweep: &Sweep) -> Result<usize> {
        self.validate()?;
        let rate = model.fastest_rate_per_s();
        let needed = (rate * sweep.sample_interval_s() / MAX_RATE_TIMES_STEP).ceil();
        if !(needed.is_finite() && needed <= MAX_STEPS_PER_SAMPLE as f64) {
            return Err(Error::invalid(
                "dynamic model",
                format!(
                    "a mode with rate {} 1/s ({:.0} Hz)",
                    crate::error::number_text(rate),
                    rate / (2.0 * std::f64::consts::PI)
                ),
                &format!(
                    "a model the RK4 integrator can follow with at most {MAX_STEPS_PER_SAMPLE} \
                     steps per sample at {} Hz: a softer soil, a heavier plate or less damping",
                    sweep.sample_rate_hz()
                ),
            ));
        }
        Ok(self.steps_per_sample.max(needed as usize))
    }
}

/// Whether, when, for how long and by how much the plate lost all contact during a run
/// (tracked at the start of every integration step).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Decoupling {
    /// The plate lost contact with everything at least once.
    pub decoupled: bool,
    /// Total time without any contact, in s.
    pub decoupled_time_s: f64,
    /// Number of separate episodes without contact.
    pub episodes: usize,
    /// When contact was first lost, in s from the sweep start.
    pub first_decoupled_s: Option<f64>,
    /// The sweep frequency at that moment, in Hz.
    pub first_decoupled_frequency_hz: Option<f64>,
    /// The largest clearance between the plate and the nearest contact point, in m (0 when it
    /// never decoupled).
    pub max_separation_m: f64,
    /// The smallest total contact force during the run, in N.
    pub min_contact_force_n: f64,
}

impl Decoupling {
    /// The total time without any contact, in s, of a run that decoupled (None when it kept
    /// contact throughout).
    pub fn time_off_s(&self) -> Option<f64> {
        self.decoupled.then_some(self.decoupled_time_s)
    }

    /// A run that kept contact throughout, its contact force never below
    /// `min_contact_force_n`.
    pub fn kept_contact(min_contact_force_n: f64) -> Self {
        Decoupling {
            decoupled: false,
            decoupled_time_s: 0.0,
            episodes: 0,
            first_decoupled_s: None,
            first_decoupled_frequency_hz: None,
            max_separation_m: 0.0,
            min_contact_force_n,
        }
    }
}

/// Running decoupling bookkeeping.
struct DecouplingTracker {
    report: Decoupling,
    in_episode: bool,
}

impl DecouplingTracker {
    fn new() -> Self {
        DecouplingTracker {
            report: Decoupling::kept_contact(f64::INFINITY),
            in_episode: false,
        }
    }

    /// Account for the state at `t_s`, standing for `duration_s` of the run.
    fn observe(&mut self, t_s: f64, duration_s: f64, contact: Contact, sweep: &Sweep) {
        let r = &mut self.report;
        r.min_contact_force_n = r.min_contact_force_n.min(contact.force_n);
        let free = contact.force_n <= 0.0;
        if free {
            if !r.decoupled {
                r.decoupled = true;
                r.first_decoupled_s = Some(t_s);
                r.first_decoupled_frequency_hz = Some(sweep.frequency_hz(t_s));
            }
            if !self.in_episode {
                r.episodes += 1;
            }
            r.decoupled_time_s += duration_s;
            r.max_separation_m = r.max_separation_m.max(contact.separation_m);
        }
        self.in_episode = free;
    }
}

/// The time series of one drive level, sampled at the sweep's rate from t = 0.
#[derive(Debug, Clone, PartialEq)]
pub struct LevelRun {
    /// Drive level in %.
    pub level_pct: f64,
    /// Peak driving force in N (under ground-force control: the weighted sum's target).
    pub drive_amplitude_n: f64,
    /// Sample rate in Hz.
    pub sample_rate_hz: f64,
    /// Integration step in s.
    pub step_s: f64,
    /// Static equilibrium displacement x_s in m.
    pub static_displacement_m: f64,
    /// Static hold-down force F_s in N.
    pub static_force_n: f64,
    /// Driving force F_d in N (the actuator force F_a of the full vibrator).
    pub drive_force_n: Vec<f64>,
    /// Plate displacement x in m (down positive, from first contact).
    pub displacement_m: Vec<f64>,
    /// Plate velocity in m/s.
    pub velocity_m_per_s: Vec<f64>,
    /// Plate acceleration in m/s².
    pub acceleration_m_per_s2: Vec<f64>,
    /// Total contact force in N.
    pub contact_force_n: Vec<f64>,
    /// Loss of contact during the run.
    pub decoupling: Decoupling,
    /// The force into the ground, the weighted sum and the body motions
    /// (docs/model.md#forces).
    pub forces: ForceSeries,
    /// What the ground-force controller did (`None` open loop).
    pub control: Option<ControlReport>,
}

impl LevelRun {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.displacement_m.len()
    }

    /// True for a run without samples (never produced by [`run_level`]).
    pub fn is_empty(&self) -> bool {
        self.displacement_m.is_empty()
    }

    /// Time of sample k in s.
    pub fn time_s(&self, k: usize) -> f64 {
        k as f64 / self.sample_rate_hz
    }
}

/// What a run keeps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mode {
    /// Every sample of every series.
    Record,
    /// Nothing but the decoupling report; stop at the first loss of contact.
    StopAtDecoupling,
}

/// Integrate `model` under `drive` from its static equilibrium through the sweep and its tail
/// (docs/model.md#single-nonlinear-spring, docs/model.md#winkler-multispring), recording every
/// series.
pub fn run_level<M: ContactModel>(
    model: &M,
    drive: &Drive,
    options: &RunOptions,
    monitor: &Monitor,
) -> Result<LevelRun> {
    integrate(model, drive, options, Mode::Record, monitor)
}

/// Whether the plate loses all contact under `drive` (the run stops as soon as it does).
pub fn decouples<M: ContactModel>(
    model: &M,
    drive: &Drive,
    options: &RunOptions,
    monitor: &Monitor,
) -> Result<bool> {
    let run = integrate(model, drive, options, Mode::StopAtDecoupling, monitor)?;
    Ok(run.decoupling.decoupled)
}

/// The integrator, its step and the decoupling bookkeeping of one run.
struct Stepper<'a, M: ContactModel> {
    system: Driven<'a, M>,
    rk: Rk4,
    step_s: f64,
    steps_per_sample: usize,
    tracker: DecouplingTracker,
}

impl<M: ContactModel> Stepper<'_, M> {
    /// The first stage of the step from `t_s`, f(t, y), written into the integrator (read it
    /// with [`Rk4::start_rate`]), with the contact state of `state`, taken from the same pass
    /// over the contacts.
    fn start(&mut self, t_s: f64, state: &[f64]) -> Contact {
        let drive_force_n = self.system.force_n(t_s);
        self.system
            .model
            .rate_and_contact(drive_force_n, state, self.rk.start_rate_mut())
    }

    /// The step from `t_s` whose first stage [`Stepper::start`] wrote, with the contact state
    /// there tracked.
    fn step_from_start(&mut self, t_s: f64, state: &mut [f64], contact: Contact) {
        self.tracker
            .observe(t_s, self.step_s, contact, self.system.drive.sweep());
        self.rk
            .step_from_start_rate(&self.system, t_s, state, self.step_s);
    }

    /// Advance `state` from sample time `t_s`, where [`Stepper::start`] gave `contact`, to
    /// the next sample, tracking the contact at every step.
    fn advance(&mut self, t_s: f64, state: &mut [f64], contact: Contact) {
        self.step_from_start(t_s, state, contact);
        for s in 1..self.steps_per_sample {
            let t = t_s + s as f64 * self.step_s;
            let contact = self.start(t, state);
            self.step_from_start(t, state, contact);
        }
    }

    /// The last sample, where [`Stepper::start`] gave `contact`: no step follows.
    fn finish(&mut self, t_s: f64, contact: Contact) {
        self.tracker
            .observe(t_s, 0.0, contact, self.system.drive.sweep());
    }
}

fn integrate<M: ContactModel>(
    model: &M,
    drive: &Drive,
    options: &RunOptions,
    mode: Mode,
    monitor: &Monitor,
) -> Result<LevelRun> {
    let sweep = drive.sweep();
    let steps_per_sample = options.steps_for(model, sweep)?;
    let samples = sweep.sample_count();
    let mut control = ground_force_loop(model, drive)?;
    let mut stepper = Stepper {
        system: Driven::new(
            model,
            drive,
            control.as_ref().map(GroundForceLoop::actuation),
            steps_per_sample,
        ),
        rk: Rk4::new(model.dimension()),
        step_s: sweep.sample_interval_s() / steps_per_sample as f64,
        steps_per_sample,
        tracker: DecouplingTracker::new(),
    };
    let mut state = model.static_state();
    let capacity = if mode == Mode::Record { samples } else { 0 };
    let mut series: [Vec<f64>; 5] = std::array::from_fn(|_| Vec::with_capacity(capacity));
    let mut forces = ForceSeries::with_capacity(capacity);
    for k in 0..samples {
        if k % CHECK_EVERY_SAMPLES == 0 {
            monitor.check()?;
            monitor.report(
                "dynamics",
                || {
                    format!(
                        "level {} %: t = {:.2} s",
                        drive.level_pct(),
                        sweep.time_s(k)
                    )
                },
                k as f64 / samples as f64,
            );
        }
        let t = sweep.time_s(k);
        let (x, v) = (state[0], state[1]);
        // The force at the sample before its steps (the same command holds through them).
        let drive_force_n = stepper.system.force_n(t);
        // The sample's rate is the first stage of its first step.
        let contact = stepper.start(t, &state);
        let sample_rate = stepper.rk.start_rate();
        let acceleration_m_per_s2 = sample_rate[1];
        let sample = (mode == Mode::Record || control.is_some())
            .then(|| model.force_sample(drive_force_n, &state, sample_rate));
        let reference_n = control.as_ref().and(sample.as_ref()).and_then(|sample| {
            match drive.control().phase_reference {
                PhaseReference::WeightedSum => Some(sample.weighted_sum_force_n),
                PhaseReference::ReactionMass => model.reaction_force_n(&state, sample_rate),
            }
        });
        if k + 1 < samples {
            stepper.advance(t, &mut state, contact);
        } else {
            stepper.finish(t, contact);
        }
        if let (Some(control), Some(sample)) = (control.as_mut(), sample) {
            control.observe(
                t,
                drive_force_n,
                sample.weighted_sum_force_n,
                reference_n.unwrap_or(0.0),
            );
            stepper.system.set_actuation(control.actuation());
        }
        if let (Mode::Record, Some(sample)) = (mode, sample) {
            for (series, value) in
                series
                    .iter_mut()
                    .zip([drive_force_n, x, v, acceleration_m_per_s2, contact.force_n])
            {
                series.push(value);
            }
            forces.push(sample);
        } else if stepper.tracker.report.decoupled {
            break;
        }
    }
    let [
        drive_force_n,
        displacement_m,
        velocity_m_per_s,
        acceleration_m_per_s2,
        contact_force_n,
    ] = series;
    let mut decoupling = stepper.tracker.report;
    if !decoupling.min_contact_force_n.is_finite() {
        decoupling.min_contact_force_n = 0.0;
    }
    Ok(LevelRun {
        level_pct: drive.level_pct(),
        drive_amplitude_n: drive.amplitude_n(),
        sample_rate_hz: sweep.sample_rate_hz(),
        step_s: stepper.step_s,
        static_displacement_m: model.static_state()[0],
        static_force_n: model.static_force_n(),
        drive_force_n,
        displacement_m,
        velocity_m_per_s,
        acceleration_m_per_s2,
        contact_force_n,
        decoupling,
        forces,
        control: control.map(GroundForceLoop::report),
    })
}

/// The ground-force loop of a controlled drive (`None` open loop); refused on a model without
/// a reaction mass.
fn ground_force_loop<M: ContactModel>(model: &M, drive: &Drive) -> Result<Option<GroundForceLoop>> {
    let spec: ControlSpec = *drive.control();
    if !spec.is_closed() {
        return Ok(None);
    }
    let state = model.static_state();
    if model.reaction_force_n(&state, &state).is_none() {
        return Err(ControlSpec::plate_only_error());
    }
    Ok(Some(GroundForceLoop::new(
        spec,
        *drive.sweep(),
        drive.amplitude_n(),
    )))
}

mod damping_search;
mod unit_sweep;

pub use damping_search::{AutoDamping, smallest_keeping_contact};

#[cfg(test)]
mod tests;
