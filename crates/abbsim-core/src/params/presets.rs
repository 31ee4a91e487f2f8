//! The built-in parameter sets: the paper's section 5 ([`Params::paper`]) and the rigid
//! two-plane set of Rodrigues et al. ([`Params::rodrigues_2011`]).

use super::validate::check;
use super::{Dimensional, Param, Params, Ratios, RotorKind};
use crate::error::Result;

impl Params {
    /// Section 5 of the paper with m = 0.01 kg (ERRATA 1), at ω/ω0 = 1:
    /// R = 0.1 m, M = 1 kg, EI = 10 N·m², L = 0.1 m, ε = 1 mm, J = MR²/4, J_z = MR²/2,
    /// D/(mR²ω0) = ζ_t = ζ_r = 0.01, two balls.
    pub fn paper() -> Self {
        match Params::from_ratios(Ratios::paper()) {
            Ok(p) => p,
            // The paper's values are constants checked by the unit tests.
            Err(e) => unreachable!("the paper's parameters are valid: {e}"),
        }
    }

    /// The papers' symmetric isotropic two-plane set (Rodrigues et al. 2011, eq. (10)) in their
    /// units, rotor `"rigid-two-plane"`: M = 1 kg, R = 1 m, bearings at ±3 m with k = 0.5 N/m
    /// and c = 0.01 N·s/m each (stored as L = 6 m, EI = 18 N·m², c_t = 0.02 N·s/m: k = 6EI/L³
    /// per bearing at ±L/2, c = c_t/2), J_t = J = 3.25 kg·m², J_p = J_z = 0.5 kg·m², races at
    /// z = ±2 m (`race_ratio` = 2) with two balls each, ω0 = √(2k/M) = 1 rad/s.
    /// `mass_ratio` = m/M (one ball), `eccentricity_ratio` = ε/R, `couple` = χ (rad),
    /// `imbalance_phase` = β (rad), `drag_ratio` = D/(mR²ω0) (the papers' c̄_b),
    /// `omega_ratio` = ω/ω0.
    ///
    /// ```
    /// use abbsim_core::{Param, Params, RotorKind};
    /// let p = Params::rodrigues_2011(0.01, 0.005, 0.005, 1.0, 0.01, 3.0).unwrap();
    /// assert_eq!(p.rotor(), RotorKind::RigidTwoPlane);
    /// assert_eq!((p.omega0(), p.get(Param::Couple), p.get(Param::RaceRatio)), (1.0, 0.005, 2.0));
    /// assert!(Params::rodrigues_2011(0.01, 0.005, f64::NAN, 1.0, 0.01, 3.0).is_err());
    /// ```
    ///
    /// # Errors
    /// [`crate::AbbError::Parameter`] naming the argument out of its domain (`mass_ratio` > 0; the
    /// others finite, `eccentricity_ratio`, `drag_ratio`, `omega_ratio` ≥ 0).
    pub fn rodrigues_2011(
        mass_ratio: f64,
        eccentricity_ratio: f64,
        couple: f64,
        imbalance_phase: f64,
        drag_ratio: f64,
        omega_ratio: f64,
    ) -> Result<Params> {
        check("mass_ratio", mass_ratio, true)?;
        check("eccentricity_ratio", eccentricity_ratio, false)?;
        check("drag_ratio", drag_ratio, false)?;
        check("omega_ratio", omega_ratio, false)?;
        let d = Dimensional {
            mass_rotor: 1.0,
            mass_ball: mass_ratio,
            radius: 1.0,
            length: 6.0,
            ei: 18.0,
            j: 3.25,
            jz: 0.5,
            eccentricity: eccentricity_ratio,
            drag: drag_ratio * mass_ratio,
            c_t: 0.02,
            c_r: 0.18,
            omega: omega_ratio,
            n_balls: 4,
        };
        Params::new(d)?
            .with_rotor(RotorKind::RigidTwoPlane)
            .with(Param::RaceRatio, 2.0)?
            .with(Param::Couple, couple)?
            .with(Param::ImbalancePhase, imbalance_phase)
    }
}
