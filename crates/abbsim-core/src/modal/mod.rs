//! Modal analysis: Campbell diagrams (whirl frequencies against spin speed), whirl direction,
//! log decrement and damping ratio, mode tracking, and forward synchronous critical speeds;
//! for the rotor alone and for the rotor with its balancer about the balanced state.
//!
//! The physics comes from the model layer only: every matrix here is the linearization
//! [`crate::linearize::linearize_model`] of a [`Model`] (the rotor alone: its [`LinearRotor`]
//! without races; with the balancer: the full model about [`Model::balanced_state`]).
//!
//! # Rotor alone (`balancer = false`)
//!
//! The spinning-frame matrices are taken to the stationary frame through the circular
//! coordinates of [`frames`] (`z = u + iv = Z e^{−iωt}` per translation/tilt pair): for an
//! axisymmetric rotor this gives time-invariant complex stationary-frame matrices
//! `M_z Z̈ + (C_z − 2iωM_z) Ż + (K_z − iωC_z − ω²M_z) Z = 0`, whose `nr` eigenvalues `s` are
//! the modes: faer's eigenvalues (only) of the complex first-order matrix, assembled per speed
//! from the pencil's polynomial in ω (up to [`POLY_MAX_SPEED`] ω0), each mode's shape `Z` the
//! null vector of `s² M_s + s C_s + K_s` ([`frames::null_vector`]). Convention: `Z = U + iV`;
//! `Im s > 0` is forward whirl (the orbit turns with the spin, from x towards y), `Im s < 0`
//! backward; the frequency is `|Im s|` (rad/s). Every rotating-frame eigenvalue is `s − iω` or
//! its conjugate (`λ_stat = λ_rot ± iω` per whirl component).
//!
//! # With the balancer (`balancer = true`)
//!
//! The balls break the axisymmetry, so the stationary frame has no time-invariant form. The
//! modes are the real modes of the rotating-frame state matrix `A` (2·ndof) about the balanced
//! state (one per complex-conjugate pair, represented by `λ` with `Im λ > 0`, and one per real
//! eigenvalue), mapped with this convention: the rotor part of a real mode,
//! `z(t) = a e^{λt} + b e^{λ̄t}` per pair (`a = (φ_u + iφ_v)/2`, `|b| = |φ_u − iφ_v|/2`), is in the
//! stationary frame `Z = a e^{(λ+iω)t} + b e^{(λ̄+iω)t}`; the mode's stationary eigenvalue is the
//! exponent of the larger component summed over the rotor pairs: `s = λ + iω` if
//! `Σ|a|² ≥ Σ|b|²`, else `s = λ̄ + iω` (same sign convention as above). A mode without rotor
//! motion (rotor share below [`BALL_ONLY`]) keeps `s = λ` (the ball angles are relative to the
//! spinning frame; their perturbation is frame-independent) and has whirl `Mixed`. Its
//! `rotor_share`/`ball_share` are kinetic-energy fractions with the diagonal blocks of the mass
//! matrix (`φ_rᴴ M_rr φ_r` against `φ_bᴴ M_bb φ_b`). The rotating-frame eigenvalues are kept
//! (`eigenvalue_rotating`), equal to [`crate::stability::analyze`]'s `eigenvalues` (structural
//! zeros there are set to exactly 0).
//!
//! # Whirl direction
//!
//! ROSS's criterion per pair: the orbit of a pair in a mode is the sum of a forward circle
//! (radius `|φ_u + iφ_v|`) and a backward circle (radius `|φ_u − iφ_v|`) at the mode's
//! stationary frequency; the pair whirls forward when the forward circle is larger (the signed
//! semi-axis ratio is positive). A mode is `Forward` if every pair that moves (amplitude above
//! 1e-6 of the largest) whirls forward, `Backward` if every one whirls backward, else `Mixed`;
//! a mode of zero stationary frequency is `Mixed`. With the balancer each pair's direction is
//! the sign of the stationary frequency of its larger component.
//!
//! # Damping
//!
//! For `s = σ + iΩ`: damping ratio `ζ = −σ/|s|`, log decrement `δ = −2πσ/|Ω|` (= 2πζ/√(1−ζ²),
//! ROSS's definition); `δ = ±∞` for Ω = 0, σ ≠ 0, and 0 for s = 0. A mode is `stable` if
//! `σ < −1e-9 · max|s|` at that speed (marginal modes, such as undamped ones or the balancer's
//! structural zeros, are not).
//!
//! ```
//! use abbsim_core::{modal::campbell, Model, Params};
//! let p = Params::paper().with(abbsim_core::Param::CT, 0.0).unwrap()
//!     .with(abbsim_core::Param::CR, 0.0).unwrap();
//! let m = Model::new(&p);
//! let c = campbell(&m, &[0.0, 100.0], false).unwrap();
//! let w1 = m.natural_frequencies().unwrap()[0];
//! assert!((c.frequency[0] - w1).abs() < 1e-9 * w1);
//! ```

pub mod aniso;
mod critical;
pub mod frames;
pub mod response;
pub mod track;

pub use critical::{critical_speeds, critical_speeds_per_direction, critical_speeds_whirl};
pub use response::{
    MAX_RESPONSE_SPEEDS, UnbalanceResponse, unbalance_response, unbalance_response_with_cancel,
};

use nalgebra::Complex;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::error::{AbbError, Result};
use crate::linalg::eigenpairs::{eigenpairs_complex, eigenpairs_real, eigenvalues_complex};
use crate::linearize::linearize_model;
use crate::model::{Imbalance, LinearRotor, Model};
use track::Tracked;

/// Rotor share below which a balancer mode counts as ball motion only.
pub const BALL_ONLY: f64 = 1e-9;

/// Relative threshold of the `stable` flag: `Re s < −STABLE_REL · max|s|`.
pub const STABLE_REL: f64 = 1e-9;

/// Most speeds one call accepts.
pub const MAX_SPEEDS: usize = 1_000_000;

/// Points of the scan that brackets critical speeds in [`critical_speeds`] (equally spaced on
/// a range of up to [`CRITICAL_SCAN_SPAN`]; see there for wider ranges).
pub const CRITICAL_SCAN_POINTS: usize = 401;

/// Width of a range, in ω0, up to which [`critical_speeds`] scans [`CRITICAL_SCAN_POINTS`]
/// equally spaced speeds (the default range 0 … 5 ω0). A wider range is scanned at steps of
/// `min(span / (CRITICAL_SCAN_POINTS − 1), max(CRITICAL_SCAN_SPAN · ω0 / (CRITICAL_SCAN_POINTS
/// − 1), CRITICAL_SCAN_REL · ω))`: as fine near the natural frequencies as the default range,
/// geometric (1 % per step) above, so that a crossing near ω0 is not stepped over on a range
/// of 10⁶ ω0.
pub const CRITICAL_SCAN_SPAN: f64 = 5.0;

/// Relative step of the geometric part of a wide scan of [`critical_speeds`].
pub const CRITICAL_SCAN_REL: f64 = 0.01;

/// Most speeds one scan of [`critical_speeds`] takes; a range that needs more (above about
/// 10⁸⁶ ω0) is refused.
pub const CRITICAL_SCAN_MAX: usize = 20_000;

/// Largest memory, in bytes, that one Campbell diagram may take while it is computed and
/// handed over (1 GiB, as an ensemble): larger requests are refused before the first speed.
pub const MAX_CAMPBELL_BYTES: usize = 1 << 30;

/// Bytes of one (speed, mode) entry of a [`Campbell`]: two complex eigenvalues, five floats,
/// the whirl, the stability flag and the line id.
pub const CAMPBELL_ENTRY_BYTES: usize = 2 * 16 + 5 * 8 + 1 + 1 + 8;

/// Bytes one (speed, mode) entry takes at the peak of [`campbell`]: the result's entry, the
/// mode kept for tracking (its shape is dropped once the next speed is tracked) and its id.
fn entry_peak_bytes() -> usize {
    CAMPBELL_ENTRY_BYTES + std::mem::size_of::<Mode>() + std::mem::size_of::<usize>()
}

/// Refuse a diagram of `speeds` speeds with (at least) `modes` modes each whose memory would
/// exceed [`MAX_CAMPBELL_BYTES`].
fn check_campbell_size(speeds: usize, modes: usize) -> Result<()> {
    let need = speeds as u128 * modes as u128 * entry_peak_bytes() as u128;
    if need > MAX_CAMPBELL_BYTES as u128 {
        return Err(AbbError::option(
            "speeds",
            format!("{speeds} speeds x {modes} modes"),
            format!(
                "the diagram would take {:.3} GB, more than the cap of {:.3} GB; use fewer \
                 speeds (the modes are the rotor's coordinates, and with the balancer every \
                 ball's too)",
                need as f64 / 1e9,
                MAX_CAMPBELL_BYTES as f64 / 1e9
            ),
        ));
    }
    Ok(())
}

/// Relative tolerance to which [`critical_speeds`] locates a crossing.
pub const CRITICAL_RTOL: f64 = 1e-10;

/// Whirl direction of a mode (see the module docs for the criterion).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Whirl {
    /// The orbit turns with the spin.
    Forward,
    /// The orbit turns against the spin.
    Backward,
    /// Pairs disagree, zero frequency, or no rotor motion.
    Mixed,
}

impl Whirl {
    /// `"forward"`, `"backward"`, `"mixed"`.
    pub fn name(self) -> &'static str {
        match self {
            Whirl::Forward => "forward",
            Whirl::Backward => "backward",
            Whirl::Mixed => "mixed",
        }
    }

    fn sign(self) -> i8 {
        match self {
            Whirl::Forward => 1,
            Whirl::Backward => -1,
            Whirl::Mixed => 0,
        }
    }
}

/// One mode at one speed.
#[derive(Debug, Clone, PartialEq)]
pub struct Mode {
    /// Stationary-frame eigenvalue `s` (rad/s), convention `Z = U + iV ∝ e^{st}`.
    pub eigenvalue: Complex<f64>,
    /// The rotating-frame eigenvalue it comes from (rad/s).
    pub eigenvalue_rotating: Complex<f64>,
    /// Whirl frequency `|Im s|`, rad/s.
    pub frequency: f64,
    /// Whirl direction.
    pub whirl: Whirl,
    /// Log decrement (1).
    pub log_dec: f64,
    /// Damping ratio ζ (1).
    pub damping_ratio: f64,
    /// Kinetic-energy fraction in the rotor coordinates (1 for the rotor alone).
    pub rotor_share: f64,
    /// Kinetic-energy fraction in the ball coordinates (0 for the rotor alone).
    pub ball_share: f64,
    /// `Re s < −STABLE_REL · max|s|`.
    pub stable: bool,
    /// Mode shape used for tracking (stationary `Z` per pair for the rotor alone; the
    /// rotating-frame displacement part of the eigenvector with the balancer), unit norm.
    pub shape: Vec<Complex<f64>>,
}

/// A Campbell diagram: the modes at each speed, ascending in frequency, tracked into lines.
/// Per-mode arrays are row-major `(omega.len(), n_modes)`; speeds with fewer modes (only with
/// the balancer, where real eigenvalues make extra modes) are padded with NaN / `None` /
/// `false` / line `usize::MAX`.
#[derive(Debug, Clone, PartialEq)]
pub struct Campbell {
    /// Spin speeds ω, rad/s.
    pub omega: Vec<f64>,
    /// Whether the modes are those of the rotor with its balancer.
    pub balancer: bool,
    /// Modes per speed (columns).
    pub n_modes: usize,
    /// Stationary-frame eigenvalues, rad/s.
    pub eigenvalue: Vec<Complex<f64>>,
    /// Rotating-frame eigenvalues, rad/s.
    pub eigenvalue_rotating: Vec<Complex<f64>>,
    /// Whirl frequencies, rad/s, ascending per speed.
    pub frequency: Vec<f64>,
    /// Whirl directions.
    pub whirl: Vec<Option<Whirl>>,
    /// Log decrements.
    pub log_dec: Vec<f64>,
    /// Damping ratios.
    pub damping_ratio: Vec<f64>,
    /// Rotor kinetic-energy fractions.
    pub rotor_share: Vec<f64>,
    /// Ball kinetic-energy fractions.
    pub ball_share: Vec<f64>,
    /// Stability flags.
    pub stable: Vec<bool>,
    /// Tracked line of each entry (MAC tracking, [`track`]); ids are 0, 1, … in order of
    /// first appearance.
    pub line: Vec<usize>,
}

/// What stays fixed along the speeds.
enum Setup {
    Rotor {
        bare: Model,
        pairs: Vec<[usize; 2]>,
        poly: Option<Box<Pencil>>,
    },
    Balancer {
        model: Model,
        q_eq: Vec<f64>,
        pairs: Vec<[usize; 2]>,
    },
    /// The rotor alone on anisotropic supports: the real stationary-frame matrices
    /// ([`aniso`]).
    RotorAniso { bare: Model },
}

fn setup(model: &Model, balancer: bool) -> Result<Setup> {
    let rotor: &LinearRotor = model.rotor();
    let pairs = frames::planar_pairs(rotor)?;
    if !balancer {
        let nr = rotor.ndof();
        let bare = Model::from_parts(rotor.clone(), vec![], Imbalance::none(nr), model.omega())?;
        if rotor.is_anisotropic() {
            return Ok(Setup::RotorAniso { bare });
        }
        let poly = Pencil::new(&bare, &pairs).map(Box::new);
        return Ok(Setup::Rotor { bare, pairs, poly });
    }
    if model.n_balls() == 0 {
        return Err(AbbError::option(
            "balancer",
            true,
            "needs n_balls >= 1 (there is no balancer with n_balls = 0; use balancer=False)",
        ));
    }
    model.refuse_friction("the modes of the balanced state with its balls (balancer = true)")?;
    model.refuse_anisotropic("the modes of the balanced state with its balls (balancer = true)")?;
    let q_eq = model.balanced_state()?;
    Ok(Setup::Balancer {
        model: model.clone(),
        q_eq,
        pairs,
    })
}

fn damping_of(s: Complex<f64>) -> (f64, f64) {
    let (sigma, big) = (s.re, s.norm());
    let zeta = if big == 0.0 { 0.0 } else { -sigma / big };
    let log_dec = if sigma == 0.0 {
        0.0
    } else if s.im == 0.0 {
        -sigma.signum() * f64::INFINITY
    } else {
        -2.0 * std::f64::consts::PI * sigma / s.im.abs()
    };
    (log_dec, zeta)
}

/// Whirl of a mode from per-pair directions (+1, −1) of the pairs that move.
fn whirl_of(dirs: &[(f64, i8)]) -> Whirl {
    let big = dirs.iter().map(|d| d.0).fold(0.0, f64::max);
    let moving: Vec<i8> = dirs
        .iter()
        .filter(|d| d.0 > 1e-6 * big && big > 0.0)
        .map(|d| d.1)
        .collect();
    if !moving.is_empty() && moving.iter().all(|&d| d > 0) {
        Whirl::Forward
    } else if !moving.is_empty() && moving.iter().all(|&d| d < 0) {
        Whirl::Backward
    } else {
        Whirl::Mixed
    }
}

/// The stationary-frame pencil `(M_s, C_s, K_s)` of the rotor alone at `omega` and its
/// first-order matrix (complex, `2p × 2p`, p = the number of planar pairs).
fn stationary_at(
    bare: &Model,
    pairs: &[[usize; 2]],
    omega: f64,
) -> Result<(
    [nalgebra::DMatrix<Complex<f64>>; 3],
    nalgebra::DMatrix<Complex<f64>>,
)> {
    let nr = bare.ndof();
    let lin = linearize_model(&bare.with_omega(omega), &vec![0.0; nr])?;
    let pencil = frames::stationary(&lin.m, &lin.c, &lin.k, pairs, omega)?;
    let a = frames::state_matrix(&pencil[0], &pencil[1], &pencil[2])?;
    Ok((pencil, a))
}

/// The modes of the rotor alone at `omega`: the eigenvalues of the complex first-order matrix
/// only (faer, balanced), each mode's shape `Z` the null vector of the pencil
/// `s² M_s + s C_s + K_s` ([`frames::null_vector`]), which is the displacement part of the
/// first-order eigenvector; [`modes_rotor_eigenpairs`] is the same from faer's eigenvectors.
fn modes_rotor(
    bare: &Model,
    pairs: &[[usize; 2]],
    poly: Option<&Pencil>,
    omega: f64,
    backward_shapes: bool,
) -> Result<Vec<Mode>> {
    let ([ms, cs, ks], a) = match poly.filter(|p| omega.abs() <= POLY_MAX_SPEED * p.scale) {
        Some(p) => p.at(omega),
        None => stationary_at(bare, pairs, omega)?,
    };
    let values = eigenvalues_complex(&a)?;
    let radius = values.iter().map(|s| s.norm()).fold(0.0, f64::max);
    let mut work = Vec::new();
    Ok(values
        .iter()
        .map(|s| {
            let zero_freq = s.im.abs() <= 1e-12 * s.norm();
            if !backward_shapes && s.im < 0.0 && !zero_freq {
                // a backward mode (every pair of a rotor-alone mode whirls with the sign of
                // Im s) whose shape the caller does not track
                let mut m = rotor_mode(*s, Vec::new(), omega, radius);
                m.whirl = Whirl::Backward;
                return m;
            }
            let z = frames::null_vector(&ms, &cs, &ks, *s, &mut work);
            rotor_mode(*s, z, omega, radius)
        })
        .collect())
}

/// Largest |ω| / ω0 at which the rotor-alone modes are assembled from the stationary pencil's
/// ω-polynomial ([`Pencil`]); above it the spinning-frame linearization is taken to the
/// stationary frame at the speed itself. The polynomial's coefficients are differences of
/// pencils at ±ω0, each rounded to ε of its size, so its entries carry an error of about
/// ε (1 + |w| + w²) ‖K‖ at w = ω/ω0: ≤ 73 ε here.
pub const POLY_MAX_SPEED: f64 = 8.0;

type CMat = nalgebra::DMatrix<Complex<f64>>;

/// The stationary-frame pencil of the rotor alone as a polynomial in w = ω/ω0, prepared once per
/// diagram: `M_s` (constant), `C_s = C0 + w C1`, `K_s = K0 + w K1 + w² K2` (the spinning-frame
/// tangents are exactly `K0 + ωK1 + ω²K2` and `C0 + ωC1`, and the frame map adds `−2iωM`,
/// `−iωC`, `−ω²M`), with `−M_s⁻¹` times each (one LU of `M_s`): the first-order matrix at a speed is
/// then assembled in O(p²) instead of a linearization, two frame maps and two solves. Fitted
/// from the pencils at w = 0, ±1 and checked at w = 2 (1e-12 of the matrices' size); `None`
/// where the check fails or any of those pencils cannot be formed (the direct path then runs,
/// and reports its own errors, at every speed).
struct Pencil {
    scale: f64,
    m: CMat,
    c: [CMat; 2],
    k: [CMat; 3],
    mc: [CMat; 2],
    mk: [CMat; 3],
}

impl Pencil {
    fn new(bare: &Model, pairs: &[[usize; 2]]) -> Option<Pencil> {
        let scale = bare.scales().omega0;
        if !(scale.is_finite() && scale > 0.0) {
            return None;
        }
        let at = |w: f64| {
            stationary_at(bare, pairs, w * scale)
                .ok()
                .map(|(pen, _)| pen)
        };
        let [m0, c0, k0] = at(0.0)?;
        let [mp, cp, kp] = at(1.0)?;
        let [mm, cm, km] = at(-1.0)?;
        let [m2, c2, k2w] = at(2.0)?;
        let k1 = (&kp - &km) * Complex::new(0.5, 0.0);
        let k2 = (&kp + &km) * Complex::new(0.5, 0.0) - &k0;
        let c1 = (&cp - &cm) * Complex::new(0.5, 0.0);
        let big = |x: &CMat| x.iter().fold(0.0f64, |a, z| a.max(z.norm()));
        let tol_m = 1e-12 * big(&m0).max(f64::MIN_POSITIVE);
        let tol_k = 1e-12 * big(&k0).max(big(&k2w)).max(f64::MIN_POSITIVE);
        let tol_c = 1e-12 * big(&c0).max(big(&c2)).max(f64::MIN_POSITIVE);
        let close = |a: &CMat, b: &CMat, tol: f64| {
            a.iter().zip(b.iter()).all(|(x, y)| (x - y).norm() <= tol)
        };
        let two = Complex::new(2.0, 0.0);
        let poly = close(&mp, &m0, tol_m)
            && close(&mm, &m0, tol_m)
            && close(&m2, &m0, tol_m)
            && close(
                &(&k0 + &k1 * two + &k2 * Complex::new(4.0, 0.0)),
                &k2w,
                tol_k,
            )
            && close(&(&c0 + &c1 * two), &c2, tol_c)
            && close(&((&cp + &cm) * Complex::new(0.5, 0.0)), &c0, tol_c);
        if !poly {
            return None;
        }
        let lu = m0.clone().lu();
        let neg = |x: &CMat| lu.solve(x).map(|v| -v);
        let mk = [neg(&k0)?, neg(&k1)?, neg(&k2)?];
        let mc = [neg(&c0)?, neg(&c1)?];
        if mk
            .iter()
            .chain(&mc)
            .any(|x| x.iter().any(|z| !(z.re.is_finite() && z.im.is_finite())))
        {
            return None;
        }
        Some(Pencil {
            scale,
            m: m0,
            c: [c0, c1],
            k: [k0, k1, k2],
            mc,
            mk,
        })
    }

    /// The pencil `(M_s, C_s, K_s)` and the first-order matrix at `omega` (rad/s).
    fn at(&self, omega: f64) -> ([CMat; 3], CMat) {
        let w = omega / self.scale;
        let (cw, cw2) = (Complex::new(w, 0.0), Complex::new(w * w, 0.0));
        let p = self.m.nrows();
        let cs = &self.c[0] + &self.c[1] * cw;
        let ks = &self.k[0] + &self.k[1] * cw + &self.k[2] * cw2;
        let mut a = CMat::zeros(2 * p, 2 * p);
        for j in 0..p {
            a[(j, p + j)] = Complex::new(1.0, 0.0);
            for i in 0..p {
                a[(p + i, j)] =
                    self.mk[0][(i, j)] + self.mk[1][(i, j)] * cw + self.mk[2][(i, j)] * cw2;
                a[(p + i, p + j)] = self.mc[0][(i, j)] + self.mc[1][(i, j)] * cw;
            }
        }
        ([self.m.clone(), cs, ks], a)
    }
}

/// [`modes_rotor`] with the shapes from faer's eigenvectors of the first-order matrix (the
/// path before the eigenvalue-only solve; kept for the cross-method test).
#[doc(hidden)]
pub fn modes_rotor_eigenpairs(model: &Model, omega: f64) -> Result<Vec<Mode>> {
    check_speed("omega", omega)?;
    let rotor: &LinearRotor = model.rotor();
    let pairs = frames::planar_pairs(rotor)?;
    let nr = rotor.ndof();
    let bare = Model::from_parts(rotor.clone(), vec![], Imbalance::none(nr), model.omega())?;
    let (_, a) = stationary_at(&bare, &pairs, omega)?;
    let e = eigenpairs_complex(&a)?;
    let np = pairs.len();
    let radius = e.values.iter().map(|s| s.norm()).fold(0.0, f64::max);
    let mut m: Vec<Mode> = e
        .values
        .iter()
        .zip(&e.vectors)
        .map(|(s, v)| rotor_mode(*s, v[..np].to_vec(), omega, radius))
        .collect();
    sort_modes(&mut m);
    Ok(m)
}

/// One mode of the rotor alone from its stationary eigenvalue `s` and displacement part `z`
/// (any scale); `radius` the largest |s| at this speed.
fn rotor_mode(s: Complex<f64>, z: Vec<Complex<f64>>, omega: f64, radius: f64) -> Mode {
    let norm = z.iter().map(|c| c.norm_sqr()).sum::<f64>().sqrt();
    let shape: Vec<Complex<f64>> = z.iter().map(|c| c / norm.max(f64::MIN_POSITIVE)).collect();
    // positive-frequency real-coordinate vector per pair: (Z, −iZ) for Im s > 0 (forward
    // circle 2|Z|, backward 0); its conjugate for Im s < 0 (forward 0, backward 2|Z|)
    let zero_freq = s.im.abs() <= 1e-12 * s.norm();
    let whirl = if zero_freq {
        Whirl::Mixed
    } else {
        let dirs: Vec<(f64, i8)> = shape
            .iter()
            .map(|c| {
                let (fwd, bwd) = if s.im > 0.0 {
                    (2.0 * c.norm(), 0.0)
                } else {
                    (0.0, 2.0 * c.norm())
                };
                (fwd + bwd, if fwd > bwd { 1 } else { -1 })
            })
            .collect();
        whirl_of(&dirs)
    };
    let (log_dec, damping_ratio) = damping_of(s);
    Mode {
        eigenvalue: s,
        eigenvalue_rotating: s - Complex::new(0.0, omega),
        frequency: s.im.abs(),
        whirl,
        log_dec,
        damping_ratio,
        rotor_share: 1.0,
        ball_share: 0.0,
        stable: s.re < -STABLE_REL * radius,
        shape,
    }
}

fn modes_balancer(
    model: &Model,
    q_eq: &[f64],
    pairs: &[[usize; 2]],
    omega: f64,
) -> Result<Vec<Mode>> {
    let lin = linearize_model(&model.with_omega(omega), q_eq)?;
    let (d, nr) = (model.ndof(), model.rotor_ndof());
    let e = eigenpairs_real(&lin.a)?;
    let radius = e.values.iter().map(|s| s.norm()).fold(0.0, f64::max);
    let iw = Complex::new(0.0, omega);
    let mut modes = Vec::new();
    for (lam, v) in e.values.iter().zip(&e.vectors) {
        if lam.im < 0.0 {
            continue; // the conjugate of a mode already counted
        }
        let phi = &v[..d];
        let energy = |range: std::ops::Range<usize>| -> f64 {
            let mut acc = Complex::new(0.0, 0.0);
            for i in range.clone() {
                for j in range.clone() {
                    acc += phi[i].conj() * lin.m[(i, j)] * phi[j];
                }
            }
            acc.re.abs()
        };
        let (er, eb) = (energy(0..nr), energy(nr..d));
        let rotor_share = if er + eb > 0.0 { er / (er + eb) } else { 0.0 };
        let circles: Vec<(f64, f64)> = pairs
            .iter()
            .map(|&[u, w]| {
                let i = Complex::new(0.0, 1.0);
                ((phi[u] + i * phi[w]).norm(), (phi[u] - i * phi[w]).norm())
            })
            .collect();
        let (sa, sb): (f64, f64) = circles
            .iter()
            .fold((0.0, 0.0), |acc, c| (acc.0 + c.0 * c.0, acc.1 + c.1 * c.1));
        let (s, whirl) = if rotor_share < BALL_ONLY {
            (*lam, Whirl::Mixed)
        } else {
            let s = if sa >= sb { lam + iw } else { lam.conj() + iw };
            let zero_freq = s.im.abs() <= 1e-12 * s.norm();
            let dirs: Vec<(f64, i8)> = circles
                .iter()
                .map(|&(a, b)| {
                    let f = if a >= b {
                        lam.im + omega
                    } else {
                        omega - lam.im
                    };
                    (a.hypot(b), if f > 0.0 { 1 } else { -1 })
                })
                .collect();
            (
                s,
                if zero_freq {
                    Whirl::Mixed
                } else {
                    whirl_of(&dirs)
                },
            )
        };
        let (log_dec, damping_ratio) = damping_of(s);
        modes.push(Mode {
            eigenvalue: s,
            eigenvalue_rotating: *lam,
            frequency: s.im.abs(),
            whirl,
            log_dec,
            damping_ratio,
            rotor_share,
            ball_share: if er + eb > 0.0 { eb / (er + eb) } else { 0.0 },
            stable: lam.re < -STABLE_REL * radius,
            shape: phi.to_vec(),
        });
    }
    Ok(modes)
}

fn modes_at(setup: &Setup, omega: f64) -> Result<Vec<Mode>> {
    modes_at_with(setup, omega, true)
}

/// [`modes_at`]; with `backward_shapes = false` the rotor-alone backward modes come without
/// their shape (empty; whirl `Backward`), for the forward lines of [`critical_speeds`].
fn modes_at_with(setup: &Setup, omega: f64, backward_shapes: bool) -> Result<Vec<Mode>> {
    let mut m = match setup {
        Setup::Rotor { bare, pairs, poly } => {
            modes_rotor(bare, pairs, poly.as_deref(), omega, backward_shapes)?
        }
        Setup::Balancer { model, q_eq, pairs } => modes_balancer(model, q_eq, pairs, omega)?,
        Setup::RotorAniso { bare } => aniso::modes(bare, omega)?,
    };
    sort_modes(&mut m);
    Ok(m)
}

/// Ascending in frequency, backward before mixed before forward at equal frequency.
fn sort_modes(m: &mut [Mode]) {
    let rank = |w: Whirl| match w {
        Whirl::Backward => 0,
        Whirl::Mixed => 1,
        Whirl::Forward => 2,
    };
    m.sort_by(|a, b| {
        a.frequency
            .total_cmp(&b.frequency)
            .then(rank(a.whirl).cmp(&rank(b.whirl)))
    });
}

/// The modes of `model` at one spin speed `omega` (rad/s, ≥ 0), ascending in frequency (see the
/// module docs).
///
/// # Errors
/// As [`campbell`].
pub fn modes(model: &Model, omega: f64, balancer: bool) -> Result<Vec<Mode>> {
    check_speed("omega", omega)?;
    modes_at(&setup(model, balancer)?, omega)
}

fn check_speed(name: &str, w: f64) -> Result<()> {
    if !(w.is_finite() && w >= 0.0) {
        return Err(AbbError::option(
            name,
            w,
            "must be finite and >= 0 rad/s (the spin is about +z)",
        ));
    }
    Ok(())
}

/// A failure at speed `i` (`w` rad/s) named by the speed when it is one of the model's
/// matrices that is out of range there (e.g. ω² overflowing at ω = 1e300 rad/s), instead of
/// an anonymous `matrix`.
fn at_speed(i: usize, w: f64, e: AbbError) -> AbbError {
    match e {
        AbbError::InvalidOption { ref name, .. } if name == "matrix" => AbbError::option(
            format!("speeds[{i}]"),
            w,
            format!("the model's matrices are not finite at this spin speed ({e})"),
        ),
        other => other,
    }
}

fn tracked(m: &[Mode]) -> Vec<Tracked<'_>> {
    m.iter()
        .map(|m| Tracked {
            shape: &m.shape,
            sign: m.whirl.sign(),
            frequency: m.frequency,
        })
        .collect()
}

/// Campbell diagram of `model` at the spin speeds `speeds` (rad/s, finite, ≥ 0, strictly
/// increasing): the rotor alone (`balancer = false`, `n_modes` = the rotor's coordinates) or
/// the rotor with its balancer about the balanced state (see the module docs for both).
///
/// # Errors
/// [`AbbError::InvalidOption`] for an empty, non-finite, negative or non-increasing `speeds`
/// (more than [`MAX_SPEEDS`], or more memory than [`MAX_CAMPBELL_BYTES`] for its modes), for
/// `balancer = true` with `n_balls = 0`, or for a rotor that is
/// not axisymmetric; [`AbbError::NoEquilibrium`] if the balanced state does not exist;
/// [`AbbError::Eigen`] if an eigen decomposition fails.
pub fn campbell(model: &Model, speeds: &[f64], balancer: bool) -> Result<Campbell> {
    campbell_with_cancel(model, speeds, balancer, &mut || false)
}

/// [`campbell`] with a cancel hook, called before every batch of speeds (the speeds are solved
/// in parallel on rayon's current pool, as many at a time as it has threads: before every speed
/// on one thread); a call returning `true` ends the computation with [`AbbError::Cancelled`];
/// Python's Ctrl-C polls it every 50 ms. The diagram does not depend on the number of threads.
///
/// # Errors
/// Those of [`campbell`], and [`AbbError::Cancelled`].
pub fn campbell_with_cancel(
    model: &Model,
    speeds: &[f64],
    balancer: bool,
    cancel: &mut dyn FnMut() -> bool,
) -> Result<Campbell> {
    if speeds.is_empty() || speeds.len() > MAX_SPEEDS {
        return Err(AbbError::option(
            "speeds",
            format!("length {}", speeds.len()),
            format!("must have 1 to {MAX_SPEEDS} entries"),
        ));
    }
    for (i, &w) in speeds.iter().enumerate() {
        check_speed(&format!("speeds[{i}]"), w)?;
        if i > 0 && w <= speeds[i - 1] {
            return Err(AbbError::option(
                format!("speeds[{i}]"),
                w,
                format!(
                    "must be greater than speeds[{}] = {} (strictly increasing)",
                    i - 1,
                    speeds[i - 1]
                ),
            ));
        }
    }
    let st = setup(model, balancer)?;
    // at least one mode per coordinate (the rotor's; with the balancer the balls' too: a
    // complex pair is one mode, each real eigenvalue one more)
    let min_modes = match &st {
        Setup::Rotor { bare, .. } | Setup::RotorAniso { bare, .. } => bare.ndof(),
        Setup::Balancer { model, .. } => model.ndof(),
    };
    check_campbell_size(speeds.len(), min_modes)?;
    let mut all: Vec<Vec<Mode>> = Vec::with_capacity(speeds.len());
    let mut lines: Vec<Vec<usize>> = Vec::with_capacity(speeds.len());
    let mut next_id = 0;
    let mut entries = 0usize;
    // the speeds' eigen-solves in parallel, one speed per thread at a time (the cancel hook
    // between batches, memory bounded by a batch's shapes); the tracking in speed order, so the
    // result does not depend on the number of threads
    let batch = rayon::current_num_threads().clamp(1, 256);
    let mut start = 0usize;
    while start < speeds.len() {
        if cancel() {
            return Err(AbbError::Cancelled);
        }
        let end = (start + batch).min(speeds.len());
        let solved: Vec<Result<Vec<Mode>>> = speeds[start..end]
            .par_iter()
            .enumerate()
            .map(|(o, &x)| modes_at(&st, x).map_err(|e| at_speed(start + o, x, e)))
            .collect();
        start = end;
        for m in solved {
            let m = m?;
            entries += m.len();
            // more real eigenvalues than the bound counted: still within the cap, or refused now
            check_campbell_size(entries, 1)?;
            let ids = match (all.last(), lines.last()) {
                (Some(prev), Some(prev_ids)) => {
                    track::assign(&tracked(prev), prev_ids, &tracked(&m), &mut next_id)
                }
                _ => {
                    next_id = m.len();
                    (0..m.len()).collect()
                }
            };
            if let Some(prev) = all.last_mut() {
                // tracked: the previous speed's shapes are not needed any more
                for mode in prev.iter_mut() {
                    mode.shape = Vec::new();
                }
            }
            all.push(m);
            lines.push(ids);
        }
    }
    let n_modes = all.iter().map(Vec::len).max().unwrap_or(0);
    let k = speeds.len();
    let nan = Complex::new(f64::NAN, f64::NAN);
    let mut c = Campbell {
        omega: speeds.to_vec(),
        balancer,
        n_modes,
        eigenvalue: vec![nan; k * n_modes],
        eigenvalue_rotating: vec![nan; k * n_modes],
        frequency: vec![f64::NAN; k * n_modes],
        whirl: vec![None; k * n_modes],
        log_dec: vec![f64::NAN; k * n_modes],
        damping_ratio: vec![f64::NAN; k * n_modes],
        rotor_share: vec![f64::NAN; k * n_modes],
        ball_share: vec![f64::NAN; k * n_modes],
        stable: vec![false; k * n_modes],
        line: vec![usize::MAX; k * n_modes],
    };
    for (i, (m, ids)) in all.iter().zip(&lines).enumerate() {
        for (j, (mode, &id)) in m.iter().zip(ids).enumerate() {
            let at = i * n_modes + j;
            c.eigenvalue[at] = mode.eigenvalue;
            c.eigenvalue_rotating[at] = mode.eigenvalue_rotating;
            c.frequency[at] = mode.frequency;
            c.whirl[at] = Some(mode.whirl);
            c.log_dec[at] = mode.log_dec;
            c.damping_ratio[at] = mode.damping_ratio;
            c.rotor_share[at] = mode.rotor_share;
            c.ball_share[at] = mode.ball_share;
            c.stable[at] = mode.stable;
            c.line[at] = id;
        }
    }
    Ok(c)
}
