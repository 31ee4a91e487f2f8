//! The experimental rig of Rodrigues, Champneys, Friswell & Wilson (J. Sound Vib. 330 (2011)
//! 385–403) as a [`System`] (issue 23): the printed tables and the reading of the stiffness
//! table (docs/guide/anisotropic.rst).

use super::{Balancer, Imbalance, System, check};
use crate::error::{AbbError, Result};
use crate::model::rigid_two_plane;

impl System {
    /// The experimental rig of Rodrigues et al., J. Sound Vib. 330 (2011) 385–403, as a system
    /// ([`rigid_two_plane::jsv2011_rig_rotor`]): its rotor on anisotropic bearings (Tables 1
    /// and 3), one race of two balls (m = 0.44 g, R = 42.8 mm) in the plane at z = −20 mm from
    /// the rotor's centre (toward B2) without the tilted-plane terms (their eq. (2)), ball drag
    /// `c_b = c̄_b m R² Ω_cyl,X` with c̄_b = `drag_ratio` (the paper simulates 0.01, 0.1, 1) and
    /// Ω_cyl,X = 1675 rpm (the measured peak; the paper does not say which), and the imbalance
    /// of `washers` removed washers (Table 2: 0 … 4; static M ε at β, the couple χ (J_t − J_p)),
    /// at the spin speed `omega` (rad/s). `printed_stiffness` takes Table 3's stiffness as each
    /// bearing's ([`rigid_two_plane::JSV2011_STIFFNESS_PRINTED`]); by default twice it
    /// ([`rigid_two_plane::JSV2011_STIFFNESS`]), which reproduces the paper's simulated peaks.
    ///
    /// # Errors
    /// [`AbbError::Parameter`] naming `washers` (above 4), `drag_ratio` (negative or not
    /// finite) or `omega`.
    pub fn jsv2011_rig(
        washers: usize,
        drag_ratio: f64,
        omega: f64,
        printed_stiffness: bool,
    ) -> Result<System> {
        // Table 2: (ε mm, χ rad, β deg) per washers removed; nw = 0 has no static part
        const TABLE2: [(f64, f64, f64); 5] = [
            (0.0, 6.1e-5, 0.0),
            (1.0e-2, 4.8e-5, 282.0),
            (1.9e-2, 5.1e-5, 247.0),
            (2.9e-2, 6.8e-5, 224.0),
            (3.9e-2, 9.2e-5, 211.0),
        ];
        let Some(&(eps_mm, chi, beta_deg)) = TABLE2.get(washers) else {
            return Err(AbbError::parameter(
                "washers",
                washers as f64,
                "must be 0 to 4 (Table 2 of the paper)",
            ));
        };
        check("drag_ratio", drag_ratio, false)?;
        let [kx, ky] = if printed_stiffness {
            rigid_two_plane::JSV2011_STIFFNESS_PRINTED
        } else {
            rigid_two_plane::JSV2011_STIFFNESS
        };
        let rotor = rigid_two_plane::jsv2011_rig_rotor(kx, ky);
        let (m, r) = (0.44e-3, 42.8e-3);
        let omega_cyl_x = 1675.0 * std::f64::consts::TAU / 60.0;
        let me = rigid_two_plane::JSV2011_MASS * eps_mm * 1e-3;
        let (jt, jp) = (1.38e-2, 1.24e-3);
        let balancer = Balancer {
            node: 0,
            n_balls: 2,
            ball_mass: m,
            radius: r,
            drag: drag_ratio * m * r * r * omega_cyl_x,
            offset: -0.020,
            tilt_terms: Some(false),
            mu_static: 0.0,
            mu_kinetic: 0.0,
        };
        let imbalance = Imbalance {
            node: 0,
            me,
            phase: beta_deg.to_radians(),
            couple: chi * (jt - jp),
            couple_phase: 0.0,
            polar_inertia: me * eps_mm * 1e-3 + (jt - jp) * chi.sin() * chi.sin(),
        };
        System::new(rotor, vec![balancer], vec![imbalance], omega)
    }
}
