//! The floating-base simulator: the robot of a URDF on a free flyer, its contact points
//! against the ground ([`crate::contact`]), effort-limited joint torques, viscous joint
//! friction and pushes at points of its links; forward dynamics by the robot-model
//! library's articulated-body algorithm, integrated by semi-implicit (symplectic) Euler
//! with `substeps` per step, so that stiff contacts stay stable at the 1 kHz loop rate.

use crate::actuator::{ActuatorConfig, Actuators};
use crate::contact::{ContactForce, ContactParams, ContactPoint};
use crate::ground::Ground;
use nalgebra::{DMatrix, Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use robot_model::floating::BASE_DOF;
use robot_model::{jacobian_times, ComputeError, Data, Model, Root};

/// What went wrong in a step.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    #[error("joint torques: {got} values, expected {want} (the model's joints in order)")]
    TorqueCount { got: usize, want: usize },
    #[error("joint torque {value} for `{joint}`: expected a finite number")]
    Torque { joint: String, value: f64 },
    #[error("robot model at t = {t} s: {error}")]
    Dynamics { t: f64, error: ComputeError },
    #[error("the state diverged at t = {0} s (non-finite velocity): the step is too long for the contact stiffness")]
    Diverged(f64),
    #[error("{0}")]
    Config(String),
}

/// The simulator's physical settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimConfig {
    /// Gravitational acceleration along −z [m/s²].
    pub gravity: f64,
    /// Integration substeps per [`Simulator::step`].
    pub substeps: usize,
    pub contact: ContactParams,
    /// Viscous joint friction [N m s/rad or N s/m].
    pub joint_damping: f64,
    /// Coulomb friction, torque lag and delay of the actuators (default: ideal).
    pub actuator: ActuatorConfig,
    /// Stops at the joints' URDF position limits (None: the limits are not enforced).
    pub joint_stops: Option<JointStops>,
}

/// A mechanical stop at each joint's URDF position limits, as a spring and a damper that
/// act only beyond a bound and only push back (a stop never pulls a joint out past its
/// bound), the way the ground contact acts on a point below the surface. A continuous
/// joint (unbounded) has none, nor one whose URDF limits are equal (none given).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointStops {
    /// [N m/rad or N/m]
    pub stiffness: f64,
    /// [N m s/rad or N s/m]
    pub damping: f64,
}

impl JointStops {
    /// The stop's generalized force on a joint at `q` moving at `v` between `lower` and
    /// `upper`: zero inside.
    pub fn force(&self, q: f64, v: f64, lower: f64, upper: f64) -> f64 {
        if q > upper {
            -(self.stiffness * (q - upper) + self.damping * v).max(0.0)
        } else if q < lower {
            (self.stiffness * (lower - q) - self.damping * v).max(0.0)
        } else {
            0.0
        }
    }

    /// An error naming the first value out of range.
    pub fn check(&self) -> Result<(), String> {
        for (name, v) in [("stiffness", self.stiffness), ("damping", self.damping)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!(
                    "joint stop {name} = {v}: expected a finite value >= 0"
                ));
            }
        }
        Ok(())
    }
}

/// A force applied at a point of a link for a while (Hyon 2007 Figs. 10, 12, 14–16).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Push {
    /// The frame it acts at and the point in that frame [m].
    pub frame: usize,
    pub offset: Vector3<f64>,
    /// The force, world frame [N].
    pub force: Vector3<f64>,
    pub start: f64,
    pub duration: f64,
}

/// The CoM [m] and the robot's total momentum, world frame: linear [kg m/s] and angular
/// about the CoM [kg m²/s].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Momentum {
    pub com: Vector3<f64>,
    pub linear: Vector3<f64>,
    pub angular: Vector3<f64>,
}

/// The simulation of one robot.
pub struct Simulator {
    pub model: Model,
    pub ground: Ground,
    pub config: SimConfig,
    pub pushes: Vec<Push>,
    /// Time [s].
    pub t: f64,
    /// The root link's pose and the generalised velocity (Pinocchio's free-flyer order:
    /// root-frame linear and angular velocity, then joint rates) and joint positions.
    pub base: Isometry3<f64>,
    pub q: Vec<f64>,
    pub v: Vec<f64>,
    /// The generalised acceleration of the last substep, and the root pose and velocity
    /// it was computed at (the state before that substep's update).
    pub acc: Vec<f64>,
    pub acc_base: Isometry3<f64>,
    pub acc_v: Vec<f64>,
    contact_frames: Vec<usize>,
    contacts: Vec<ContactPoint>,
    /// The contact forces of the last substep, one per contact frame.
    pub forces: Vec<ContactForce>,
    /// The joint torques the actuators produced at the end of the last step: the command
    /// clamped to the effort limits, then delayed and lagged (`actuator`).
    pub applied: Vec<f64>,
    /// The clamped command of the last step.
    commanded: Vec<f64>,
    /// Per joint: the substeps it spent beyond its URDF position limits, and the time it
    /// first went beyond, with or without [`SimConfig::joint_stops`] (so that a run that
    /// leaves a joint's range says so, whether or not it was stopped).
    pub beyond_limits: Vec<(u64, Option<f64>)>,
    actuators: Actuators,
    pub data: Data,
    jac: DMatrix<f64>,
    tau: Vec<f64>,
}

impl Simulator {
    /// A simulator of `model` with contact points at `contact_frames`, the root at
    /// `base`, the joints at `q`, at rest.
    pub fn new(
        model: Model,
        contact_frames: Vec<usize>,
        ground: Ground,
        config: SimConfig,
        base: Isometry3<f64>,
        q: Vec<f64>,
    ) -> Result<Self, SimError> {
        let model = model.with_root(Root::FreeFlyer);
        config.contact.check().map_err(SimError::Config)?;
        config.actuator.check().map_err(SimError::Config)?;
        if let Some(stops) = &config.joint_stops {
            stops.check().map_err(SimError::Config)?;
        }
        ground.check().map_err(SimError::Config)?;
        let n = model.nq();
        if q.len() != n || q.iter().any(|x| !x.is_finite()) {
            return Err(SimError::Config(format!(
                "initial joint positions {q:?}: expected {n} finite values"
            )));
        }
        if config.substeps == 0 || !(config.gravity.is_finite() && config.joint_damping >= 0.0) {
            return Err(SimError::Config(format!(
                "{config:?}: expected at least one substep, finite gravity, non-negative damping"
            )));
        }
        let nv = model.nv();
        Ok(Self {
            data: Data::new(&model),
            jac: DMatrix::zeros(3, nv),
            tau: vec![0.0; nv],
            acc: vec![0.0; nv],
            acc_base: base,
            acc_v: vec![0.0; nv],
            v: vec![0.0; nv],
            q,
            base,
            contacts: vec![ContactPoint::default(); contact_frames.len()],
            forces: vec![ContactForce::default(); contact_frames.len()],
            applied: vec![0.0; n],
            commanded: vec![0.0; n],
            beyond_limits: vec![(0, None); n],
            actuators: Actuators::new(config.actuator, n),
            contact_frames,
            pushes: Vec::new(),
            t: 0.0,
            model,
            ground,
            config,
        })
    }

    /// Advances `dt` seconds with joint torques `tau` (model order), held for the step.
    /// A torque beyond the joint's effort limit is clamped to it (a URDF effort of 0 is
    /// taken as no limit given); the actuators then delay and lag it. A step of 0 s only
    /// evaluates the forces, and does not count as a step of the actuators' delay.
    pub fn step(&mut self, tau: &[f64], dt: f64) -> Result<(), SimError> {
        let n = self.model.nq();
        if tau.len() != n {
            return Err(SimError::TorqueCount {
                got: tau.len(),
                want: n,
            });
        }
        for (j, (&x, l)) in tau.iter().zip(&self.model.limits).enumerate() {
            if !x.is_finite() {
                return Err(SimError::Torque {
                    joint: self.model.joint_names[j].clone(),
                    value: x,
                });
            }
            self.commanded[j] = if l.effort > 0.0 {
                x.clamp(-l.effort, l.effort)
            } else {
                x
            };
        }
        if dt > 0.0 || self.config.actuator.delay_steps == 0 {
            self.actuators.command(&self.commanded);
        }
        let h = dt / self.config.substeps as f64;
        for _ in 0..self.config.substeps {
            self.substep(h)?;
        }
        Ok(())
    }

    /// The generalised forces of contacts, pushes, torques and friction at the current
    /// state into `self.tau` (kinematics updated first).
    fn forces(&mut self) -> Result<(), ComputeError> {
        self.model.forward(&mut self.data, &self.base, &self.q)?;
        let nv = self.v.len();
        self.tau[..BASE_DOF].fill(0.0);
        let a = &self.config.actuator;
        for j in 0..self.model.nq() {
            let v = self.v[BASE_DOF + j];
            let mut t = self.applied[j] - self.config.joint_damping * v;
            if a.coulomb_friction > 0.0 {
                t += a.friction(v);
            }
            if let Some(l) = self.model.limits.get(j) {
                let q = self.q[j];
                if l.lower < l.upper && (q > l.upper || q < l.lower) {
                    if let Some(stops) = &self.config.joint_stops {
                        t += stops.force(q, v, l.lower, l.upper);
                    }
                    let b = &mut self.beyond_limits[j];
                    b.0 += 1;
                    b.1.get_or_insert(self.t);
                }
            }
            self.tau[BASE_DOF + j] = t;
        }
        for (i, &frame) in self.contact_frames.iter().enumerate() {
            let p = self
                .model
                .frame_jacobian(&self.data, frame, &mut self.jac)?;
            let vp = jacobian_times(&self.jac, &self.v);
            let f = self.contacts[i].force(&p, &vp, &self.ground, self.t, &self.config.contact);
            add_transpose(&self.jac, &f.force, &mut self.tau[..nv]);
            self.forces[i] = f;
        }
        for push in &self.pushes {
            if self.t < push.start || self.t >= push.start + push.duration {
                continue;
            }
            let frame = &self.model.frames[push.frame];
            let p = (self.model.frame_placement(&self.data, push.frame)
                * Point3::from(push.offset))
            .coords;
            self.model
                .point_jacobian(&self.data, frame.body, &p, &mut self.jac)?;
            add_transpose(&self.jac, &push.force, &mut self.tau[..nv]);
        }
        Ok(())
    }

    fn substep(&mut self, h: f64) -> Result<(), SimError> {
        self.actuators.advance(h);
        let joints = &self.v[BASE_DOF..];
        self.applied
            .copy_from_slice(self.actuators.transmit(h, &self.q, joints));
        self.forces().map_err(at(self.t))?;
        self.model
            .forward_dynamics(
                &mut self.data,
                &self.v,
                &self.tau,
                self.config.gravity,
                &mut self.acc,
            )
            .map_err(at(self.t))?;
        self.acc_base = self.base;
        self.acc_v.copy_from_slice(&self.v);
        for (v, a) in self.v.iter_mut().zip(&self.acc) {
            *v += h * a;
        }
        if self.v.iter().any(|x| !x.is_finite()) {
            return Err(SimError::Diverged(self.t));
        }
        // Positions with the new velocities: the root's twist is in its own frame.
        let lin = Vector3::new(self.v[0], self.v[1], self.v[2]);
        let ang = Vector3::new(self.v[3], self.v[4], self.v[5]);
        let r = self.base.rotation;
        self.base = Isometry3::from_parts(
            Translation3::from(self.base.translation.vector + r * lin * h),
            r * UnitQuaternion::from_scaled_axis(ang * h),
        );
        for (q, v) in self.q.iter_mut().zip(&self.v[BASE_DOF..]) {
            *q += h * v;
        }
        self.t += h;
        Ok(())
    }

    /// The CoM [m] and its velocity [m/s] at the current state (kinematics updated), from
    /// the CoM Jacobian in the simulator's workspace: nothing allocates.
    pub fn com_state(&mut self) -> Result<(Vector3<f64>, Vector3<f64>), SimError> {
        let error = at(self.t);
        self.model
            .forward(&mut self.data, &self.base, &self.q)
            .map_err(error)?;
        self.model
            .com_jacobian(&self.data, &mut self.jac)
            .map_err(error)?;
        Ok((self.data.com, jacobian_times(&self.jac, &self.v)))
    }

    /// The generalised momentum M(q) v at the current state (kinematics updated).
    fn generalised_momentum(&mut self) -> Result<nalgebra::DVector<f64>, SimError> {
        let error = at(self.t);
        self.model
            .forward(&mut self.data, &self.base, &self.q)
            .map_err(error)?;
        let nv = self.v.len();
        let mut m = DMatrix::zeros(nv, nv);
        self.model
            .mass_matrix(&mut self.data, &mut m)
            .map_err(error)?;
        Ok(m * nalgebra::DVector::from_column_slice(&self.v))
    }

    /// Kinetic plus gravitational potential energy [J] at the current state.
    pub fn energy(&mut self) -> Result<f64, SimError> {
        let h = self.generalised_momentum()?;
        let kinetic = 0.5 * h.iter().zip(&self.v).map(|(h, v)| h * v).sum::<f64>();
        Ok(kinetic + self.model.total_mass * self.config.gravity * self.data.com.z)
    }

    /// The CoM and the total momentum at the current state.
    pub fn momentum(&mut self) -> Result<Momentum, SimError> {
        let h = self.generalised_momentum()?;
        // The base rows of M v: linear momentum and angular momentum about the root's
        // origin, both in the root frame.
        let r = self.base.rotation;
        let p = r * Vector3::new(h[0], h[1], h[2]);
        let l_origin = r * Vector3::new(h[3], h[4], h[5]);
        let c = self.data.com;
        let l_com = l_origin - (c - self.base.translation.vector).cross(&p);
        Ok(Momentum {
            com: c,
            linear: p,
            angular: l_com,
        })
    }

    /// [`check_joint_stability`] of this simulator's model and settings at its current
    /// configuration, for steps of `dt` seconds.
    pub fn check_joint_stability(&self, dt: f64) -> Result<(), SimError> {
        check_joint_stability(&self.model, &self.base, &self.q, &self.config, dt)
    }

    /// The contact frames, in the order of [`Simulator::forces`].
    pub fn contact_frames(&self) -> &[usize] {
        &self.contact_frames
    }
}

/// The integrator's stability at each joint for steps of `dt` seconds, at the current
/// configuration (sim_robot checks it once, at the initial one). Semi-implicit Euler over
/// a substep h of a joint held by a spring k and a damper c (the stop's, and the viscous
/// friction c_f, which acts everywhere) on an effective inertia m = 1 / (M⁻¹)_jj is
/// stable exactly when h² k + 2 h c < 4 m: the update's matrix [[1 − a, h (1 − b)],
/// [−a / h, 1 − b]], a = h² k / m, b = h c / m, has its eigenvalues in the unit circle iff
/// 0 < b < 2 and a + 2 b < 4. A joint beyond that bound diverges the first time it reaches
/// its stop (measured on the humanoid, no gravity, the joint driven into its stop: the
/// ankle roll at 1 substep with the shipped stop, or at 10 with a 100 N m s/rad damper),
/// so the configuration is refused, naming the worst joint and the fewest substeps at
/// which every joint passes. The bound is the two-sided linear one and the inertia is the
/// free-floating robot's (a foot in the air): a stop only pushes, which can keep a joint
/// beyond the bound from diverging (the Gifu ankle with a 10 N m s/rad damper at 10
/// substeps, b = 2.4, held), so a refusal errs on the safe side.
pub fn check_joint_stability(
    model: &Model,
    base: &Isometry3<f64>,
    q: &[f64],
    config: &SimConfig,
    dt: f64,
) -> Result<(), SimError> {
    let nv = model.nv();
    let mut data = Data::new(model);
    let mut m = DMatrix::zeros(nv, nv);
    let inverse = model
        .forward(&mut data, base, q)
        .and_then(|()| model.mass_matrix(&mut data, &mut m))
        .ok()
        .and_then(|()| m.cholesky())
        .map(|c| c.inverse());
    let Some(m_inv) = inverse else {
        return Err(SimError::Config(format!(
            "the mass matrix at the initial joint positions {q:?} is not positive definite"
        )));
    };
    let h = dt / config.substeps as f64;
    // Per joint: its name, the stop's stiffness and damping, the effective inertia's
    // inverse; the worst joint at this substep names the error.
    let joints = model.joint_names.iter().enumerate().map(|(j, name)| {
        let limited = model.limits.get(j).is_some_and(|l| l.lower < l.upper);
        let (k, c_stop) = match &config.joint_stops {
            Some(s) if limited => (s.stiffness, s.damping),
            _ => (0.0, 0.0),
        };
        (name, k, c_stop, m_inv[(BASE_DOF + j, BASE_DOF + j)])
    });
    let margin = |h: f64, k: f64, c_stop: f64, inv: f64| {
        (h * h * k + 2.0 * h * (c_stop + config.joint_damping)) * inv
    };
    let worst = joints
        .clone()
        .map(|(name, k, c, inv)| (margin(h, k, c, inv), name, k, c, inv))
        .max_by(|a, b| a.0.total_cmp(&b.0));
    let Some((worst, name, k, c_stop, inv)) = worst.filter(|w| w.0 >= 4.0) else {
        return Ok(());
    };
    // The fewest substeps at which every joint passes (each margin falls with h).
    let passes = |n: u32| {
        joints
            .clone()
            .all(|(_, k, c, inv)| margin(dt / f64::from(n), k, c, inv) < 4.0)
    };
    let fewest = (1..=100_000)
        .find(|&n| passes(n))
        .map_or("more than 100000".to_string(), |n| n.to_string());
    Err(SimError::Config(format!(
        "joint `{name}`: its stop (stiffness {k} N m/rad, damping {c_stop} N m s/rad) and \
         friction ({} N m s/rad) on its effective inertia {:.3e} kg m² are too stiff for {} \
         substeps of a {dt} s step: the integrator would diverge at the stop \
         ((h² k + 2 h c) / m = {worst:.2}, stable below 4); use {fewest} substeps (every \
         joint passes there) or a softer stop",
        config.joint_damping,
        1.0 / inv,
        config.substeps,
    )))
}

/// A robot-model failure at sim time `t` as a [`SimError`].
fn at(t: f64) -> impl Fn(ComputeError) -> SimError + Copy {
    move |error| SimError::Dynamics { t, error }
}

/// tau += Jᵀ f.
fn add_transpose(jac: &DMatrix<f64>, f: &Vector3<f64>, tau: &mut [f64]) {
    for (c, t) in tau.iter_mut().enumerate() {
        *t += jac[(0, c)] * f.x + jac[(1, c)] * f.y + jac[(2, c)] * f.z;
    }
}
