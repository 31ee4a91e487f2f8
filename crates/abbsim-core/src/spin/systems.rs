//! The systems the integrators see: a model under a prescribed spin ([`Scheduled`]) or driven by
//! a motor ([`Driven`]).

use std::cell::{Cell, RefCell};

use super::schedule::{Motor, Schedule, Spin};
use super::terms::{SpinTerms, omega_dot_coefficient};
use crate::error::{AbbError, Result};
use crate::model::{MechanicalSystem, Model, SpinState};

/// A built-in rotor model under a prescribed spin ω(t): `M q̈ + N(q, q̇; ω(t)) + ω̇(t) g(q)`.
/// The integrators step onto the kinks of ω̇ ([`MechanicalSystem::breakpoints`]) and select the
/// piece of the schedule for each step ([`MechanicalSystem::begin_step`]).
#[derive(Debug)]
pub struct Scheduled<'a> {
    abb: &'a Model,
    /// The spin terms, or why the model has none (the drive torque is then not defined).
    terms: std::result::Result<SpinTerms, AbbError>,
    schedule: Schedule,
    kinks: Vec<f64>,
    piece: Cell<Option<usize>>,
}

impl<'a> Scheduled<'a> {
    /// The model `abb` under the prescribed spin `spin`. Its spin terms come from the model; a
    /// model without them (e.g. a rotor from matrices without its polar inertia) still runs —
    /// the equations of motion do not need them — and only its drive torque is undefined
    /// ([`Scheduled::terms`] says why).
    ///
    /// # Errors
    /// [`AbbError::InvalidOption`] if `spin` is a motor.
    pub fn for_model(abb: &'a Model, spin: &Spin) -> Result<Self> {
        let schedule = Schedule::new(spin).ok_or_else(|| {
            AbbError::option("spin", spin, "a motor-driven spin is not a schedule")
        })?;
        let kinks = schedule.kinks();
        Ok(Scheduled {
            abb,
            terms: SpinTerms::from_model(abb),
            schedule,
            kinks,
            piece: Cell::new(None),
        })
    }

    fn piece_at(&self, t: f64) -> usize {
        self.piece.get().unwrap_or_else(|| self.schedule.piece(t))
    }

    /// (ω, ω̇) at time t, on the piece selected by the last `begin_step` (or the piece of t).
    pub fn spin_at(&self, t: f64) -> (f64, f64) {
        let k = self.piece_at(t);
        (self.schedule.omega(k, t), self.schedule.omega_dot(k))
    }

    /// The spin state (ω, ω̇, θ) at time t, on the piece selected by the last `begin_step`.
    pub fn spin_state(&self, t: f64) -> SpinState {
        let k = self.piece_at(t);
        SpinState::new(
            self.schedule.omega(k, t),
            self.schedule.omega_dot(k),
            self.schedule.angle(k, t),
        )
    }

    /// The spin angle θ at an output time t (continuous: any piece gives it).
    pub fn angle_at(&self, t: f64) -> f64 {
        self.schedule.angle(self.schedule.piece(t), t)
    }

    /// (ω, ω̇) reported at an output time: left limit at a kink, right limit at t = 0.
    pub fn spin_output(&self, t: f64) -> (f64, f64) {
        let mut k = self.schedule.piece(t);
        if t > 0.0 && k > 0 && self.schedule.t[k - 1] == t {
            k -= 1;
        }
        (self.schedule.omega(k, t), self.schedule.omega_dot(k))
    }

    /// The rotor's spin terms, which the drive torque needs.
    ///
    /// # Errors
    /// As [`SpinTerms::from_model`]: what the model lacks for them.
    pub fn terms(&self) -> Result<&SpinTerms> {
        self.terms.as_ref().map_err(Clone::clone)
    }

    /// The model.
    pub fn abb(&self) -> &Model {
        self.abb
    }
}

impl MechanicalSystem for Scheduled<'_> {
    fn ndof(&self) -> usize {
        self.abb.ndof()
    }

    fn n_balls(&self) -> usize {
        self.abb.n_balls()
    }

    fn mass_force(&self, t: f64, q: &[f64], qd: &[f64], mass: &mut [f64], force: &mut [f64]) {
        self.abb
            .mass_force_spin(self.spin_state(t), q, qd, mass, force);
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
        self.abb
            .tangents_spin(self.spin_state(t), q, qd, qdd, dq, dqd);
    }

    fn breakpoints(&self) -> &[f64] {
        &self.kinks
    }

    fn begin_step(&self, t: f64) {
        self.piece.set(Some(self.schedule.piece(t)));
    }
}

/// The ABB with its spin driven by a motor: coordinates (q, θ), rates (q̇, ω). The rows of q
/// are `M q̈ + N(q, q̇; ω) + g(q) ω̇`, the θ row is `τ(q, q̇, q̈, ω, ω̇) + I_m ω̇ − τ_motor(ω)`
/// (I_m the armature's inertia). Tangents: analytic for the rows of q, their column of ω exact
/// ([`Model::residual_spin_derivatives`]); the θ row by central differences of τ (cheap: τ is
/// an explicit function).
#[derive(Debug)]
pub struct Driven<'a> {
    abb: &'a Model,
    terms: SpinTerms,
    motor: Motor,
    scratch: RefCell<Scratch>,
}

/// Work arrays of [`Driven`] (sizes d² and d for the inner system of d coordinates).
#[derive(Debug)]
struct Scratch {
    m1: Vec<f64>,
    m2: Vec<f64>,
    f1: Vec<f64>,
    f2: Vec<f64>,
    e1: Vec<f64>,
    e2: Vec<f64>,
}

impl<'a> Driven<'a> {
    /// The model `abb` driven by `motor` (the spin terms come from the model).
    ///
    /// # Errors
    /// As [`SpinTerms::from_model`].
    pub fn new(abb: &'a Model, motor: &Motor) -> Result<Self> {
        let terms = SpinTerms::from_model(abb)?;
        let d = terms.ndof();
        let z = |n: usize| vec![0.0; n];
        Ok(Driven {
            abb,
            terms,
            motor: motor.clone(),
            scratch: RefCell::new(Scratch {
                m1: z(d * d),
                m2: z(d * d),
                f1: z(d),
                f2: z(d),
                e1: z(d + 1),
                e2: z(d + 1),
            }),
        })
    }

    /// The rotor's spin terms.
    pub fn terms(&self) -> &SpinTerms {
        &self.terms
    }

    /// The model.
    pub fn abb(&self) -> &Model {
        self.abb
    }

    /// The motor.
    pub fn motor(&self) -> &Motor {
        &self.motor
    }

    /// The θ-row residual at (q, q̇, q̈) with ω, ω̇ the last entries of q̇, q̈.
    fn theta_residual(&self, qe: &[f64], qde: &[f64], qdde: &[f64]) -> f64 {
        let d = self.terms.ndof();
        let spin = SpinState::new(qde[d], qdde[d], qe[d]);
        self.terms
            .drive_torque(spin, &qe[..d], &qde[..d], &qdde[..d])
            + self.motor.inertia * spin.omega_dot
            - self.motor.torque(spin.omega)
    }
}

impl MechanicalSystem for Driven<'_> {
    fn ndof(&self) -> usize {
        self.terms.ndof() + 1
    }

    /// The balls are followed by θ: the output helpers see them only after θ is removed.
    fn n_balls(&self) -> usize {
        self.abb.n_balls()
    }

    fn mass_force(&self, _t: f64, q: &[f64], qd: &[f64], mass: &mut [f64], force: &mut [f64]) {
        let d = self.terms.ndof();
        let de = d + 1;
        let w = qd[d];
        let mut guard = self.scratch.borrow_mut();
        let sc = &mut *guard;
        // the q block, then spread into the (d+1)² layout
        self.abb.mass_force_spin(
            SpinState::new(w, 0.0, q[d]),
            &q[..d],
            &qd[..d],
            &mut sc.m1,
            &mut force[..d],
        );
        mass.fill(0.0);
        for i in 0..d {
            mass[i * de..i * de + d].copy_from_slice(&sc.m1[i * d..(i + 1) * d]);
        }
        // the θ column: the model's ω̇ coefficient (its residual is linear in ω̇)
        omega_dot_coefficient(
            self.abb,
            w,
            &q[..d],
            &qd[..d],
            &mut sc.m2,
            &mut sc.f1,
            &mut sc.f2,
        );
        for i in 0..d {
            mass[i * de + d] = sc.f2[i];
        }
        let f1 = &mut sc.f1;
        let (i_theta, rest) = self.terms.torque_row(w, q[d], &q[..d], &qd[..d], f1);
        mass[d * de..d * de + d].copy_from_slice(f1);
        mass[d * de + d] = i_theta + self.motor.inertia;
        force[d] = rest - self.motor.torque(w);
    }

    fn tangents(
        &self,
        _t: f64,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        dq: &mut [f64],
        dqd: &mut [f64],
    ) {
        let d = self.terms.ndof();
        let de = d + 1;
        let (w, wd) = (qd[d], qdd[d]);
        let mut sc = self.scratch.borrow_mut();
        let Scratch {
            m1,
            m2,
            f1,
            f2,
            e1,
            e2,
        } = &mut *sc;
        let spin = SpinState::new(w, wd, q[d]);
        self.abb
            .tangents_spin(spin, &q[..d], &qd[..d], &qdd[..d], m1, m2);
        dq.fill(0.0);
        dqd.fill(0.0);
        for i in 0..d {
            dq[i * de..i * de + d].copy_from_slice(&m1[i * d..(i + 1) * d]);
            dqd[i * de..i * de + d].copy_from_slice(&m2[i * d..(i + 1) * d]);
        }
        // column ω of the q rows: ∂(M q̈ + N)/∂ω, exact (Model::residual_spin_derivatives)
        self.abb.residual_spin_derivatives(
            spin,
            &q[..d],
            &qd[..d],
            &qdd[..d],
            m1,
            f1,
            f2,
            &mut e1[..d],
        );
        for i in 0..d {
            dqd[i * de + d] = f2[i];
        }
        // column θ of the q rows: only anisotropic supports depend on the spin angle
        if self.abb.rotor().is_anisotropic() {
            self.abb
                .aniso_theta_derivative(spin, &q[..d], &qd[..d], &mut f2[..]);
            for i in 0..d {
                dq[i * de + d] = f2[i];
            }
        }
        // row θ by central differences of the explicit torque
        e1.copy_from_slice(q);
        e2.copy_from_slice(qd);
        for j in 0..de {
            let hq = 1e-7 * q[j].abs().max(1e-3);
            e1[j] = q[j] + hq;
            let rp = self.theta_residual(e1, qd, qdd);
            e1[j] = q[j] - hq;
            let rm = self.theta_residual(e1, qd, qdd);
            e1[j] = q[j];
            dq[d * de + j] = (rp - rm) / (2.0 * hq);
            let hv = 1e-7 * qd[j].abs().max(1e-3);
            e2[j] = qd[j] + hv;
            let rp = self.theta_residual(q, e2, qdd);
            e2[j] = qd[j] - hv;
            let rm = self.theta_residual(q, e2, qdd);
            e2[j] = qd[j];
            dqd[d * de + j] = (rp - rm) / (2.0 * hv);
        }
        // the θ row's dependence on q̈ enters through the mass row: ∂(row · q̈)/∂q is included
        // above since theta_residual takes q̈
    }
}
