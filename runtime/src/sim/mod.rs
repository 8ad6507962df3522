//! The vehicle simulator: a 7-DOF in-wheel-motor EV plant, roads, courses, driver, scenarios, metrics.
//!
//! It stands in for the paper's CarSim: a planar body (v_x, v_y, γ, x, y, ψ) with four wheel
//! spins ([`plant`]), combined-slip Magic Formula tyres ([`tyre`]), in-wheel motors with the
//! Table 3 envelope ([`motor`]), μ per wheel from its position ([`road`]), the ISO 3888-1 course
//! ([`course`]), a preview driver ([`driver`]) and the built-in manoeuvres ([`mod@scenario`]). It
//! drives any [`Controller`] at a fixed control period and grades the run ([`metrics`]).
//!
//! # One control period
//!
//! At t_k: the μ under each wheel is read from the road at the contact points, the wheel loads
//! follow from the accelerations of the previous period, the [`Sensors`] are assembled and the
//! controller is called; its torques go through the motor envelope and lag, the driver updates
//! the steer angle, and the plant integrates over the period (Heun's method by default, inputs held). The sample of
//! t_k records the state at t_k, what the controller saw and returned, and the tyre forces at
//! t_k under the applied inputs. Stepping never allocates ([`Simulation::step`]); [`run`]
//! preallocates its trace.
//!
//! # Conventions
//!
//! ISO 8855 axes: x forward, y left, z up, yaw anticlockwise positive; SI units, angles in rad.
//! Wheels are ordered fl fr rl rr ([`crate::WHEELS`]). Wheel torques are positive when driving and
//! negative when braking regeneratively; regeneration fades out at standstill and the motors
//! never drive a wheel backwards ([`motor::REGEN_FADE_SPEED`]). The slip angle α is positive when the contact patch
//! slides left (the lateral force then points right, eq 10's sign); β = atan2(v_y, v_x), the direction of the CG's velocity (regularised below 0.5 m/s of speed).
//! Cornering stiffnesses are positive (the convention of [`crate::kernels::reference`]).
//! The sensors are ideal: true states and the true μ under each wheel, as the paper assumes of its
//! observer; a_x, a_y and β̇ are the mean values over the last control period.
//!
//! # What the model leaves out
//!
//! A control engineer comparing strategies on it should know: no roll, pitch or heave dynamics
//! (loads are quasi-static, one period late); no tyre relaxation length, camber or aligning
//! moment; both front wheels steer by δ_f (no Ackermann, no steering compliance); the motors
//! are ideal torque sources within their envelope and lag (no efficiency, no battery limit);
//! no brakes other than the motors. The tyre coefficients beyond the cited 320i shape set are
//! typical values, documented in [`tyre`].
//!
//! ```
//! use yawc_runtime::sim::{self, Overrides};
//! use yawc_runtime::{Command, Controller, Sensors};
//!
//! /// Equal torque split, no yaw control: holds speed with a proportional law.
//! struct Cruise;
//! impl Controller for Cruise {
//!     fn reset(&mut self) {}
//!     fn step(&mut self, s: &Sensors, _dt: f64) -> Command {
//!         let torque = 1411.0 * 2.0 * (s.vx_des - s.vx) * 0.3 / 4.0 + 15.0;
//!         Command { torque: [torque; 4], ..Command::default() }
//!     }
//! }
//!
//! let scenario = sim::scenario("dlc-dry", &Overrides::default()).unwrap();
//! let run = sim::run(&scenario, &mut Cruise);
//! assert!(run.metrics.completed);
//! ```

pub mod course;
pub mod driver;
pub mod metrics;
pub mod motor;
pub mod plant;
pub mod plot;
pub mod record;
pub mod road;
pub mod scenario;
pub mod tyre;

pub use course::{Course, DoubleLaneChange, LaneSection};
pub use driver::{Driver, DriverParams, PreviewAxis, Steering};
pub use metrics::{Metrics, MetricsAccumulator};
pub use motor::{MotorParams, Motors};
pub use plant::{
    Integrator, Plant, PlantInput, PlantParams, PlantRate, PlantState, WheelOutputs, GRAVITY,
};
pub use plot::{write_plots, PlotError};
pub use record::{summary_json, write_csv, write_csv_to, write_json, Sample, Trace, CSV_COLUMNS};
pub use road::{Patch, Road};
pub use scenario::{
    scenario, scenarios, End, Overrides, Scenario, ScenarioError, ScenarioSpec, SpeedProfile,
};
pub use tyre::{MagicFormula, OperatingPoint, Tyre, TyreForce};

use crate::kernels::reference::{
    limited, paper_sideslip_limit, paper_yaw_rate_limit, BicycleParams,
};
use crate::{Command, Controller, Sensors};

/// Sideslip beyond which a run is abandoned as spun out (rad): 90°.
pub const SPIN_OUT_SIDESLIP: f64 = core::f64::consts::FRAC_PI_2;

/// A finished run: every sample and the metrics.
#[derive(Clone, Debug, PartialEq)]
pub struct Run {
    /// One sample per control period.
    pub trace: Trace,
    /// The grading.
    pub metrics: Metrics,
}

/// A scenario being simulated, one control period per [`Simulation::step`].
#[derive(Clone, Debug)]
pub struct Simulation<'a> {
    scenario: &'a Scenario,
    plant: Plant,
    bicycle: BicycleParams,
    state: PlantState,
    motors: Motors,
    driver: Driver,
    time: f64,
    steps: usize,
    max_steps: usize,
    /// Body-frame accelerations and sideslip rate over the last period.
    ax: f64,
    ay: f64,
    beta_dot: f64,
    metrics: MetricsAccumulator,
    finished: bool,
    reached_end: bool,
    // Values the period before already computed and the next one needs again, kept so that
    // each is computed once; the trigonometric ones carry the angle they belong to and are
    // used only while it is unchanged.
    /// `(δ_f, sin δ_f, cos δ_f)` of the driver's steer, from the last integration step.
    steer_trig: (f64, f64, f64),
    /// `(ψ, sin ψ, cos ψ)` of the present state, from the last integration step.
    heading_trig: (f64, f64, f64),
    /// β of the present state.
    beta: f64,
    /// `(μ, β_lim)` of the grading's eq 5 sideslip limit.
    sideslip_limit: (f64, f64),
}

impl<'a> Simulation<'a> {
    /// Start `scenario`: the car at the origin heading +x at the scenario speed, wheels rolling
    /// freely, steer straight, motors idle.
    pub fn new(scenario: &'a Scenario) -> Self {
        let plant = Plant::new(scenario.plant);
        Simulation {
            scenario,
            plant,
            bicycle: scenario.plant.bicycle(),
            state: PlantState::rolling(scenario.speed, scenario.plant.wheel_radius),
            motors: Motors::default(),
            driver: Driver::default(),
            time: 0.0,
            steps: 0,
            max_steps: scenario.max_steps(),
            ax: 0.0,
            ay: 0.0,
            beta_dot: 0.0,
            metrics: MetricsAccumulator::default(),
            finished: scenario.max_steps() == 0,
            reached_end: false,
            steer_trig: (0.0, 0.0, 1.0),
            heading_trig: (0.0, 0.0, 1.0),
            beta: sideslip(scenario.speed, 0.0),
            sideslip_limit: (f64::NAN, f64::NAN),
        }
    }

    /// Start from an explicit plant state instead of the scenario's rolling start.
    pub fn with_state(scenario: &'a Scenario, state: PlantState) -> Self {
        Simulation {
            state,
            beta: sideslip(state.vx, state.vy),
            ..Simulation::new(scenario)
        }
    }

    /// The scenario.
    pub fn scenario(&self) -> &Scenario {
        self.scenario
    }

    /// The plant state at the present time.
    pub fn state(&self) -> &PlantState {
        &self.state
    }

    /// The present time (s).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The delivered motor torques (N·m).
    pub fn motor_torque(&self) -> [f64; 4] {
        self.motors.torque
    }

    /// Whether the run is over (end reached, time out, spun out or non-finite).
    pub fn is_finished(&self) -> bool {
        self.finished
    }

    /// The metrics of the periods simulated so far.
    pub fn metrics(&self) -> Metrics {
        self.metrics.finish(self.reached_end)
    }

    /// μ under each wheel at the present contact points.
    pub fn wheel_mu(&self) -> [f64; 4] {
        self.wheel_mu_at(&self.heading_sin_cos())
    }

    fn heading_sin_cos(&self) -> (f64, f64) {
        let (heading, sin, cos) = self.heading_trig;
        if heading.to_bits() == self.state.heading.to_bits() {
            (sin, cos)
        } else {
            (libm::sin(self.state.heading), libm::cos(self.state.heading))
        }
    }

    fn wheel_mu_at(&self, &(sin_psi, cos_psi): &(f64, f64)) -> [f64; 4] {
        let mut mu = [0.0; 4];
        for (m, (xi, yi)) in mu.iter_mut().zip(self.scenario.plant.wheel_positions()) {
            let x = self.state.x + xi * cos_psi - yi * sin_psi;
            let y = self.state.y + xi * sin_psi + yi * cos_psi;
            *m = self.scenario.road.mu_at(x, y, &self.scenario.course);
        }
        mu
    }

    /// What the controller would receive now.
    pub fn sensors(&self) -> Sensors {
        self.sensors_at(&self.heading_sin_cos())
    }

    fn sensors_at(&self, heading: &(f64, f64)) -> Sensors {
        let s = &self.state;
        let (_, alpha) = self.plant.slips_steered(s, self.steer_sin_cos());
        Sensors {
            vx: s.vx,
            vy: s.vy,
            yaw_rate: s.yaw_rate,
            beta: self.beta,
            beta_dot: self.beta_dot,
            ax: self.ax,
            ay: self.ay,
            delta_f: self.driver.delta_f,
            vx_des: self.scenario.speed_demand(self.time),
            fz: self.plant.wheel_loads(self.ax, self.ay),
            mu: self.wheel_mu_at(heading),
            omega: s.omega,
            alpha,
        }
    }

    /// `(sin δ_f, cos δ_f)` of the driver's present steer angle.
    fn steer_sin_cos(&self) -> (f64, f64) {
        let (delta, sin, cos) = self.steer_trig;
        if delta.to_bits() == self.driver.delta_f.to_bits() {
            (sin, cos)
        } else {
            (
                libm::sin(self.driver.delta_f),
                libm::cos(self.driver.delta_f),
            )
        }
    }

    /// Whether the body outline is outside a lane section it overlaps.
    fn outside_lanes(&self, &(sin_psi, cos_psi): &(f64, f64)) -> bool {
        let s = &self.state;
        let [front_left, front_right, rear_left, rear_right] = self.scenario.plant.body_corners();
        // Around the outline: front-left, front-right, rear-right, rear-left.
        let outline = [front_left, front_right, rear_right, rear_left].map(|(xi, yi)| {
            (
                s.x + xi * cos_psi - yi * sin_psi,
                s.y + xi * sin_psi + yi * cos_psi,
            )
        });
        self.scenario.course.outline_outside_lanes(&outline)
    }

    /// One control period: sense, call `controller`, actuate, integrate. Returns the sample of
    /// the period's start. After the run has finished it returns the last state unchanged.
    pub fn step<C: Controller + ?Sized>(&mut self, controller: &mut C) -> Sample {
        let dt = self.scenario.control_period;
        let heading = self.heading_sin_cos();
        let sensors = self.sensors_at(&heading);
        if self.finished {
            return self.sample(
                &sensors,
                &Command::default(),
                &WheelOutputs::default(),
                &heading,
            );
        }
        let mut command = controller.step(&sensors, dt);
        for torque in command.torque.iter_mut() {
            if !torque.is_finite() {
                *torque = 0.0;
            }
        }
        let params = &self.scenario.plant;
        self.motors
            .update(&params.motor, &command.torque, &self.state.omega, dt);
        let delta_f = self.driver.update_oriented(
            &self.scenario.steering,
            &self.scenario.course,
            &self.state,
            heading,
            self.time,
            dt,
        );
        let input = PlantInput {
            delta_f,
            torque: self.motors.torque,
            mu: sensors.mu,
            fz: sensors.fz,
        };
        let substeps = self.scenario.plant_substeps.max(1);
        let h = dt / f64::from(substeps);
        let start = self.state;
        let integrator = self.scenario.integrator;
        let (mut state, _, outputs, trig) = self
            .plant
            .integrate_oriented(integrator, &start, &input, h, heading);
        self.steer_trig = (delta_f, trig.steer.0, trig.steer.1);
        for _ in 1..substeps {
            state = self.plant.integrate(integrator, &state, &input, h).0;
        }
        self.heading_trig = if substeps == 1 {
            (state.heading, trig.next_heading.0, trig.next_heading.1)
        } else {
            (f64::NAN, 0.0, 1.0)
        };
        let sample = self.sample(&sensors, &command, &outputs, &heading);
        let graded = {
            let (x0, x1) = self.scenario.course.graded_span();
            sample.x >= x0 && sample.x <= x1
        };
        self.metrics.observe(&sample, dt, graded);

        // Accelerations over the period, at its midpoint: a_x = v̇_x − γ v_y, a_y = v̇_y + γ v_x.
        let vx_dot = (state.vx - start.vx) / dt;
        let vy_dot = (state.vy - start.vy) / dt;
        let vx_mid = 0.5 * (state.vx + start.vx);
        let vy_mid = 0.5 * (state.vy + start.vy);
        let yaw_mid = 0.5 * (state.yaw_rate + start.yaw_rate);
        self.ax = vx_dot - yaw_mid * vy_mid;
        self.ay = vy_dot + yaw_mid * vx_mid;
        let speed_squared = (vx_mid * vx_mid + vy_mid * vy_mid).max(0.25);
        self.beta_dot = (vx_mid * vy_dot - vy_mid * vx_dot) / speed_squared;
        self.state = state;
        self.time = (self.steps + 1) as f64 * dt;
        self.steps += 1;

        self.reached_end = match self.scenario.end {
            End::Distance(x) => self.state.x >= x,
            End::Time(t) => self.time >= t - 0.5 * dt,
        };
        let sideslip_now = sideslip(self.state.vx, self.state.vy);
        self.beta = sideslip_now;
        let healthy = self.state.is_finite()
            && sideslip_now.abs() < SPIN_OUT_SIDESLIP
            && self.ax.is_finite()
            && self.ay.is_finite();
        let spun_out = !healthy;
        if spun_out {
            // Keep the last finite state and accelerations: the run is over, and what a caller
            // reads afterwards stays finite.
            self.state = start;
            self.beta = sensors.beta;
            if !(self.ax.is_finite() && self.ay.is_finite() && self.beta_dot.is_finite()) {
                self.ax = 0.0;
                self.ay = 0.0;
                self.beta_dot = 0.0;
            }
        }
        self.finished = self.reached_end || spun_out || self.steps >= self.max_steps;
        sample
    }

    fn sample(
        &mut self,
        sensors: &Sensors,
        command: &Command,
        outputs: &WheelOutputs,
        heading: &(f64, f64),
    ) -> Sample {
        let s = &self.state;
        let mu_mean = 0.25 * sensors.mu.iter().sum::<f64>();
        let (yaw_rate_intent, sideslip_intent) =
            self.bicycle.steady_state(sensors.vx, sensors.delta_f);
        let yaw_rate_limit = paper_yaw_rate_limit(mu_mean, sensors.vx);
        if self.sideslip_limit.0.to_bits() != mu_mean.to_bits() {
            self.sideslip_limit = (mu_mean, paper_sideslip_limit(mu_mean));
        }
        let sideslip_limit = self.sideslip_limit.1;
        let mut fx = [0.0; 4];
        let mut fy = [0.0; 4];
        for i in 0..4 {
            fx[i] = outputs.force[i].fx;
            fy[i] = outputs.force[i].fy;
        }
        Sample {
            time: self.time,
            x: s.x,
            y: s.y,
            heading: s.heading,
            sensors: *sensors,
            command: *command,
            torque: self.motors.torque,
            steer_applied: self.driver.delta_f,
            kappa: outputs.kappa,
            fx,
            fy,
            direct_yaw_moment: outputs.direct_yaw_moment,
            mu_mean,
            yaw_rate_ref: limited(yaw_rate_intent, yaw_rate_limit),
            sideslip_ref: limited(sideslip_intent, sideslip_limit),
            yaw_rate_intent,
            sideslip_intent,
            path_offset: self.scenario.course.centre_offset(s.x, s.y).unwrap_or(0.0),
            preview_error: self.driver.preview_error,
            outside_lanes: self.outside_lanes(heading),
            outside_stability_region: metrics::outside_stability_region(
                sensors.beta,
                sensors.beta_dot,
            ),
        }
    }
}

/// Sideslip angle β, the direction of the CG's velocity in the body frame: `atan2(v_y, v_x)`,
/// in (−180°, 180°], so a car sliding sideways is at ±90° and one travelling backwards beyond
/// (which [`SPIN_OUT_SIDESLIP`] ends as spun out). At standstill (under [`STANDSTILL_SPEED`],
/// where the direction is noise) `atan2(v_y, STANDSTILL_SPEED)`, small and continuous with the
/// forward value at `v_x = STANDSTILL_SPEED`. It used to be `atan2(v_y, max(|v_x|, 0.5))`,
/// which folds a backwards car into (−90°, 90°): a spin then never ended the run, and β
/// disagreed with β̇ (taken from the unfolded velocities) in sign.
fn sideslip(vx: f64, vy: f64) -> f64 {
    if vx >= STANDSTILL_SPEED || vx.hypot(vy) >= STANDSTILL_SPEED {
        libm::atan2(vy, vx)
    } else {
        libm::atan2(vy, STANDSTILL_SPEED)
    }
}

/// Speed below which the sideslip is regularised (m/s).
const STANDSTILL_SPEED: f64 = 0.5;

/// Run the whole manoeuvre with `controller` (reset first) and grade it.
pub fn run<C: Controller + ?Sized>(scenario: &Scenario, controller: &mut C) -> Run {
    controller.reset();
    let mut simulation = Simulation::new(scenario);
    let mut samples = Vec::with_capacity(scenario.expected_steps());
    while !simulation.is_finished() {
        samples.push(simulation.step(controller));
    }
    Run {
        trace: Trace { samples },
        metrics: simulation.metrics(),
    }
}
