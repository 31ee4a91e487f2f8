//! Stick and slip in time: the system the integrators see when balls have friction.
//!
//! [`Frictional`] wraps a model's system (constant spin, a prescribed spin, a motor) and adds
//! to it the rolling resistance of [`crate::model::friction`] for the current mode of every
//! ball with friction: rolling forward, rolling backward, or stuck. Under the true stick law it
//! has one event function per such ball:
//!
//! * rolling with sign s: `g = s φ̇` (the ball comes to rest relative to the race when it
//!   falls to 0);
//! * stuck: `g = μ_s N R − |τ|`, with τ the torque that holds the ball (the frictionless
//!   residual of its row at the constrained accelerations) and N its normal load there (the
//!   ball slips when it falls below 0).
//!
//! Both integrators locate the first event of a step on their dense output, end the step
//! there and restart after [`MechanicalSystem::on_events`]. There the modes are re-decided
//! together: every ball whose rate has reached 0 is held tentatively, and while a held ball
//! needs more than μ_s N R the one that needs the most is released to roll in the direction
//! of its holding torque (it accelerates that way: the torque exceeds μ_s N R ≥ μ_k N R). A
//! ball that comes to rest has its rate set to exactly 0, so a stuck ball does not creep.
//! Every change is logged as a [`BallEvent`].

use std::cell::RefCell;

use serde::{Deserialize, Serialize};

use crate::error::{AbbError, Result};
use crate::linalg::{lu_factor, lu_solve};
use crate::model::{BallMode, FrictionBall, FrictionLaw, MechanicalSystem, Model, SpinState};
use crate::spin::{Driven, Scheduled};

/// A system built on a model, which [`Frictional`] can add friction to: the model, the spin
/// state its rows see, and where ω is a coordinate.
pub trait FrictionHost: MechanicalSystem {
    /// The model.
    fn model(&self) -> &Model;
    /// The spin state of the model's rows at (t, q̇): ω and the ω̇ already in the force
    /// vector (0 where ω is a coordinate). The friction terms do not read θ.
    fn friction_spin(&self, t: f64, qd: &[f64]) -> SpinState;
    /// The coordinate whose rate is ω (a motor-driven spin), if any.
    fn omega_col(&self) -> Option<usize> {
        None
    }
}

impl FrictionHost for Model {
    fn model(&self) -> &Model {
        self
    }
    fn friction_spin(&self, t: f64, _qd: &[f64]) -> SpinState {
        SpinState::constant_at(self.omega(), t)
    }
}

impl FrictionHost for Scheduled<'_> {
    fn model(&self) -> &Model {
        self.abb()
    }
    fn friction_spin(&self, t: f64, _qd: &[f64]) -> SpinState {
        self.spin_state(t)
    }
}

impl FrictionHost for Driven<'_> {
    fn model(&self) -> &Model {
        self.abb()
    }
    fn friction_spin(&self, _t: f64, qd: &[f64]) -> SpinState {
        SpinState::constant(qd[self.abb().ndof()])
    }
    fn omega_col(&self) -> Option<usize> {
        Some(self.abb().ndof())
    }
}

/// What changed for a ball at an event.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum EventKind {
    /// The ball's mode at the start of the run.
    Start,
    /// It came to rest and static friction holds it.
    Stick,
    /// It was held and starts to roll.
    Slip,
    /// It came to rest but cannot be held: it rolls back.
    Reverse,
}

impl EventKind {
    /// `"start"`, `"stick"`, `"slip"` or `"reverse"`.
    pub fn name(self) -> &'static str {
        match self {
            EventKind::Start => "start",
            EventKind::Stick => "stick",
            EventKind::Slip => "slip",
            EventKind::Reverse => "reverse",
        }
    }
}

/// A change of a ball's mode at time `t`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BallEvent {
    /// Time, s.
    pub t: f64,
    /// The ball (0-based over all the model's balls, races in order).
    pub ball: usize,
    /// What happened.
    pub kind: EventKind,
    /// The ball's mode from then on.
    pub mode: BallMode,
}

/// Work arrays of [`Frictional`].
#[derive(Debug)]
struct Scratch {
    mass: Vec<f64>,
    force: Vec<f64>,
    piv: Vec<usize>,
    /// The frictionless rows (mass row, then force) of the balls, stride ld + 1.
    rows: Vec<f64>,
    qdd: Vec<f64>,
}

/// A model's system with the rolling resistance of its balls (module docs).
#[derive(Debug)]
pub struct Frictional<'a, S: FrictionHost> {
    inner: &'a S,
    balls: Vec<FrictionBall>,
    law: FrictionLaw,
    modes: RefCell<Vec<BallMode>>,
    log: RefCell<Vec<BallEvent>>,
    scratch: RefCell<Scratch>,
    /// The holds of the last evaluation of the event functions.
    holds: RefCell<Vec<Hold>>,
}

/// How far a held ball is from slipping: its holding torque τ (N·m) and its limit μ_s N R.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hold {
    /// The torque that holds the ball, N·m (the friction must supply it).
    pub tau: f64,
    /// μ_s N R, N·m.
    pub limit: f64,
}

impl<'a, S: FrictionHost> Frictional<'a, S> {
    /// `inner` with the friction of its model's balls under `law`.
    ///
    /// # Errors
    /// [`AbbError::InvalidOption`] for a smooth law whose velocity is not finite and > 0.
    pub fn new(inner: &'a S, law: FrictionLaw) -> Result<Self> {
        if let FrictionLaw::Smooth { velocity } = law
            && !(velocity.is_finite() && velocity > 0.0)
        {
            return Err(AbbError::option(
                "friction_velocity",
                velocity,
                "must be finite and > 0 (rad/s)",
            ));
        }
        let balls = inner.model().friction_balls();
        let d = inner.ndof();
        let nb = balls.len();
        Ok(Frictional {
            inner,
            law,
            modes: RefCell::new(vec![BallMode::Forward; nb]),
            log: RefCell::new(Vec::new()),
            scratch: RefCell::new(Scratch {
                mass: vec![0.0; d * d],
                force: vec![0.0; d],
                piv: vec![0; d],
                rows: vec![0.0; nb * (d + 1)],
                qdd: vec![0.0; d],
            }),
            holds: RefCell::new(vec![
                Hold {
                    tau: 0.0,
                    limit: 0.0
                };
                nb
            ]),
            balls,
        })
    }

    /// The balls with friction.
    pub fn balls(&self) -> &[FrictionBall] {
        &self.balls
    }

    /// The current modes (one per ball with friction).
    pub fn modes(&self) -> Vec<BallMode> {
        self.modes.borrow().clone()
    }

    /// Set the modes (one per ball with friction), e.g. to continue a run or to evaluate the
    /// equations in a chosen mode.
    ///
    /// # Errors
    /// [`AbbError::InvalidOption`] if `modes` has the wrong length.
    pub fn set_modes(&self, modes: &[BallMode]) -> Result<()> {
        if modes.len() != self.balls.len() {
            return Err(AbbError::option(
                "modes",
                format!("length {}", modes.len()),
                format!(
                    "must have one entry per ball with friction ({})",
                    self.balls.len()
                ),
            ));
        }
        self.modes.borrow_mut().copy_from_slice(modes);
        Ok(())
    }

    /// The events so far.
    pub fn take_log(&self) -> Vec<BallEvent> {
        std::mem::take(&mut *self.log.borrow_mut())
    }

    /// Decide the initial modes at t with state `y` (a ball with φ̇ ≠ 0 rolls; one at rest is
    /// held if friction can hold it) and log them.
    ///
    /// # Errors
    /// [`AbbError::Convergence`] if the accelerations cannot be solved for.
    pub fn start(&self, t: f64, y: &mut [f64]) -> Result<()> {
        let d = self.inner.ndof();
        {
            let mut modes = self.modes.borrow_mut();
            for (b, m) in self.balls.iter().zip(modes.iter_mut()) {
                let rate = y[d + b.row];
                *m = if self.law != FrictionLaw::Stick || rate != 0.0 {
                    BallMode::rolling(rate)
                } else {
                    BallMode::Stuck
                };
            }
        }
        if self.law == FrictionLaw::Stick {
            self.settle(t, y, &vec![false; self.balls.len()])?;
        }
        let modes = self.modes.borrow();
        let mut log = self.log.borrow_mut();
        log.clear();
        for (b, &m) in self.balls.iter().zip(modes.iter()) {
            log.push(BallEvent {
                t,
                ball: b.ball,
                kind: EventKind::Start,
                mode: m,
            });
        }
        Ok(())
    }

    /// The holding torque and limit of every ball (meaningful for the stuck ones) at (t, y) in
    /// the current modes, or `None` if the mass matrix is singular.
    pub fn holds(&self, t: f64, y: &[f64]) -> Option<Vec<Hold>> {
        let mut out = vec![
            Hold {
                tau: 0.0,
                limit: 0.0
            };
            self.balls.len()
        ];
        self.holds_into(t, y, &mut out).then_some(out)
    }

    fn holds_into(&self, t: f64, y: &[f64], out: &mut [Hold]) -> bool {
        let d = self.inner.ndof();
        let (q, qd) = y.split_at(d);
        let modes = self.modes.borrow();
        let mut guard = self.scratch.borrow_mut();
        let sc = &mut *guard;
        self.inner.mass_force(t, q, qd, &mut sc.mass, &mut sc.force);
        for (k, b) in self.balls.iter().enumerate() {
            let r = &mut sc.rows[k * (d + 1)..(k + 1) * (d + 1)];
            r[..d].copy_from_slice(&sc.mass[b.row * d..(b.row + 1) * d]);
            r[d] = sc.force[b.row];
        }
        let model = self.inner.model();
        let spin = self.inner.friction_spin(t, qd);
        let col = self.inner.omega_col();
        model.add_friction(
            &self.balls,
            &modes,
            self.law,
            spin,
            col,
            q,
            qd,
            d,
            &mut sc.mass,
            &mut sc.force,
        );
        if !lu_factor(&mut sc.mass, d, &mut sc.piv) {
            return false;
        }
        for (a, f) in sc.qdd.iter_mut().zip(&sc.force) {
            *a = -f;
        }
        lu_solve(&sc.mass, d, &sc.piv, &mut sc.qdd);
        let load_spin = match col {
            Some(c) => SpinState {
                omega: qd[c],
                omega_dot: sc.qdd[c],
                ..spin
            },
            None => spin,
        };
        let qm = &q[..model.ndof()];
        let qdm = &qd[..model.ndof()];
        let qddm = &sc.qdd[..model.ndof()];
        for (k, b) in self.balls.iter().enumerate() {
            let r = &sc.rows[k * (d + 1)..(k + 1) * (d + 1)];
            let tau = -(r[..d].iter().zip(&sc.qdd).map(|(a, x)| a * x).sum::<f64>() + r[d]);
            let nr = model.normal_load_torque(b, load_spin, qm, qdm, qddm);
            out[k] = Hold {
                tau,
                limit: b.mu_static * nr,
            };
        }
        out.iter().all(|h| h.tau.is_finite() && h.limit.is_finite())
    }

    /// Re-decide the modes at t: release `forced` held balls, then while a held ball needs
    /// more than its limit release the one that needs the most; project the state.
    fn settle(&self, t: f64, y: &mut [f64], forced: &[bool]) -> Result<()> {
        let d = self.inner.ndof();
        let nb = self.balls.len();
        let mut holds = vec![
            Hold {
                tau: 0.0,
                limit: 0.0
            };
            nb
        ];
        let fail = || AbbError::Convergence {
            t,
            h: 0.0,
            iterations: 0,
            residual: f64::NAN,
            reason: "friction: singular mass matrix or non-finite forces when deciding which \
                     balls stick"
                .into(),
        };
        let mut released_forced = false;
        for _ in 0..=nb {
            if !self.holds_into(t, y, &mut holds) {
                return Err(fail());
            }
            let mut modes = self.modes.borrow_mut();
            if !released_forced {
                released_forced = true;
                let mut any = false;
                for k in 0..nb {
                    if forced[k] && modes[k] == BallMode::Stuck {
                        modes[k] = BallMode::rolling(holds[k].tau);
                        any = true;
                    }
                }
                if any {
                    continue;
                }
            }
            let worst = (0..nb)
                .filter(|&k| modes[k] == BallMode::Stuck)
                .map(|k| (k, holds[k].tau.abs() - holds[k].limit))
                .filter(|&(_, v)| v > 0.0)
                .max_by(|a, b| a.1.total_cmp(&b.1));
            match worst {
                Some((k, _)) => modes[k] = BallMode::rolling(holds[k].tau),
                None => break,
            }
        }
        let modes = self.modes.borrow();
        for (b, m) in self.balls.iter().zip(modes.iter()) {
            if *m == BallMode::Stuck {
                y[d + b.row] = 0.0;
            }
        }
        Ok(())
    }
}

impl<S: FrictionHost> MechanicalSystem for Frictional<'_, S> {
    fn ndof(&self) -> usize {
        self.inner.ndof()
    }

    fn n_balls(&self) -> usize {
        self.inner.n_balls()
    }

    fn mass_force(&self, t: f64, q: &[f64], qd: &[f64], mass: &mut [f64], force: &mut [f64]) {
        self.inner.mass_force(t, q, qd, mass, force);
        let d = self.inner.ndof();
        self.inner.model().add_friction(
            &self.balls,
            &self.modes.borrow(),
            self.law,
            self.inner.friction_spin(t, qd),
            self.inner.omega_col(),
            q,
            qd,
            d,
            mass,
            force,
        );
    }

    fn tangents(
        &self,
        t: f64,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        dq: &mut [f64],
        dqd: &mut [f64],
    ) {
        self.inner.tangents(t, q, qd, qdd, dq, dqd);
        let d = self.inner.ndof();
        self.inner.model().add_friction_tangents(
            &self.balls,
            &self.modes.borrow(),
            self.law,
            self.inner.friction_spin(t, qd),
            self.inner.omega_col(),
            q,
            qd,
            qdd,
            d,
            dq,
            dqd,
        );
    }

    fn breakpoints(&self) -> &[f64] {
        self.inner.breakpoints()
    }

    fn begin_step(&self, t: f64) {
        self.inner.begin_step(t);
    }

    fn n_events(&self) -> usize {
        if self.law == FrictionLaw::Stick {
            self.balls.len()
        } else {
            0
        }
    }

    fn events(&self, t: f64, y: &[f64], g: &mut [f64]) {
        let d = self.inner.ndof();
        let any_stuck = self.modes.borrow().contains(&BallMode::Stuck);
        let mut holds = self.holds.borrow_mut();
        if any_stuck && !self.holds_into(t, y, &mut holds) {
            holds.fill(Hold {
                tau: f64::NAN,
                limit: f64::NAN,
            });
        }
        let modes = self.modes.borrow();
        for (k, (b, m)) in self.balls.iter().zip(modes.iter()).enumerate() {
            g[k] = match m {
                BallMode::Stuck => {
                    let h = holds[k];
                    // NaN (unsolvable) counts as a fall, so the event is located and reported
                    let v = h.limit - h.tau.abs();
                    if v.is_nan() { -1.0 } else { v }
                }
                _ => m.sign() * y[d + b.row],
            };
        }
    }

    fn on_events(&self, t: f64, y: &mut [f64], fired: &[bool]) -> Result<()> {
        let d = self.inner.ndof();
        let before = self.modes();
        let mut forced = vec![false; self.balls.len()];
        {
            let mut modes = self.modes.borrow_mut();
            for (k, f) in fired.iter().enumerate() {
                if !*f {
                    continue;
                }
                if modes[k] == BallMode::Stuck {
                    forced[k] = true;
                } else {
                    modes[k] = BallMode::Stuck;
                    y[d + self.balls[k].row] = 0.0;
                }
            }
        }
        self.settle(t, y, &forced)?;
        let after = self.modes();
        let mut log = self.log.borrow_mut();
        for (k, (a, b)) in before.iter().zip(&after).enumerate() {
            let kind = match (a, b) {
                _ if a == b && !fired[k] => continue,
                (BallMode::Stuck, BallMode::Stuck) => continue,
                (_, BallMode::Stuck) => EventKind::Stick,
                (BallMode::Stuck, _) => EventKind::Slip,
                _ => {
                    // a rolling ball whose rate reached 0 and that rolls on: backward, or
                    // forward again (a touch of zero)
                    y[d + self.balls[k].row] = 0.0;
                    EventKind::Reverse
                }
            };
            log.push(BallEvent {
                t,
                ball: self.balls[k].ball,
                kind,
                mode: *b,
            });
        }
        Ok(())
    }
}
