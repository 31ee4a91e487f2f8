//! A rotor from its stationary-frame matrices, as finite-element codes give them, converted to
//! abbsim's spinning frame — the one place where that conversion and its assumption live.
//!
//! # The stationary-frame equations
//!
//! ```text
//! M q̈ + (C + Ω G) q̇ + C_rot q̇_rel + K q = f        (SI; Ω the spin speed, rad/s)
//! ```
//!
//! with `M` the mass, `K` the stiffness, `C` damping acting on absolute velocities (bearings,
//! supports), `G` the gyroscopic matrix (skew; the term is Ω G q̇), `C_rot` damping that rotates
//! with the shaft (material damping; it sees the velocity relative to the spinning frame), all
//! over the rotor's lateral coordinates, grouped per node into a translation pair (x, y) and,
//! where the node tilts, a tilt pair (a, b) — a about x, b about y, right-handed: a point of the
//! node's plane at axial distance z moves by (z·b, −z·a), the convention of ROSS's beam elements.
//! Every coordinate must belong to exactly one pair.
//!
//! # To the spinning frame
//!
//! With every pair turned by the spin angle θ (θ' = ω): `q = R(θ) q_s`, `R` a rotation in each
//! pair, generator `S` ((S q)_x = −q_y, (S q)_y = q_x per pair, the same for (a, b)). When every
//! matrix commutes with `R` — the rotor and its supports are **axisymmetric** — `Rᵀ A R = A` and
//! the equations in the spinning coordinates are exactly
//!
//! ```text
//! M q̈_s + (C + C_rot + ω(2 M S + G)) q̇_s + (K + ω C S + ω²(M S² + G S) + ω̇ (M S + G/2)) q_s = Rᵀ f
//! ```
//!
//! i.e. the [`LinearRotor`] with `C0 = C + C_rot`, `C1 = 2 M S + G`, `K0 = K`, `K1 = C S`,
//! `K2 = M S² + G S`, `E = M S + G/2`; translation pairs with a lumped mass are written as
//! frame pairs instead, whose terms the model generates ([`StationaryRotor::to_spinning`]). The
//! Euler matrix is the
//! rotation-invariant one of a prescribed spin angle (form (B) of docs/spin-euler-terms.md:
//! E − Eᵀ = C1, so the drive torque follows from the model). For the built-in rotors these are
//! exactly their own spinning-frame matrices (the frame kinematics of their translation pairs
//! written out), which `tests/systems` checks.
//!
//! **The conversion is exact only for an axisymmetric rotor**, so [`StationaryRotor::new`]
//! checks it: every matrix must commute with the rotation of every pair, `‖S A − A S‖ ≤ 1e-9 ‖A‖`
//! (max norms), and refuses a rotor that does not, naming the matrix, the node and the size of
//! the violation (anisotropic or cross-coupled supports make the spinning-frame equations
//! time-periodic: not a silent approximation here). At the door it also checks shapes,
//! finiteness, a symmetric positive-definite `M` (Cholesky), symmetric `K`, `C`, `C_rot` and a
//! skew `G` (to 1e-9 relative), and that the nodes' pairs cover every coordinate once.

use serde::{Deserialize, Serialize};

use crate::error::{AbbError, Result};
use crate::model::rotor::{LinearRotor, Node};

/// Relative tolerance of the symmetry and axisymmetry checks (the matrices come from arithmetic
/// in an FE code).
pub const STRUCTURE_TOL: f64 = 1e-9;

/// A rotor given by its stationary-frame matrices (SI), checked (module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StationaryRotor {
    /// Coordinate names, length n.
    pub coords: Vec<String>,
    /// Mass matrix M, row-major n × n.
    pub mass: Vec<f64>,
    /// Stiffness K.
    pub stiffness: Vec<f64>,
    /// Damping C on absolute velocities (bearings, supports).
    pub damping: Vec<f64>,
    /// Damping C_rot rotating with the shaft (acting on spinning-frame velocities).
    pub damping_rotating: Vec<f64>,
    /// Gyroscopic matrix G (skew): the term Ω G q̇.
    pub gyroscopic: Vec<f64>,
    /// Per node its translation pair and, if it tilts, its tilt pair.
    pub nodes: Vec<Node>,
    /// Polar moment of inertia about the spin axis, kg·m² (the drive torque and a motor need
    /// it; `None`: not given).
    pub polar_inertia: Option<f64>,
}

/// Scale the stiffness of `r` for the supports' anisotropy δ ([`crate::Param::Anisotropy`]):
/// entries within the x–z plane (each node's x and its rotation about y, b) × (1 + δ), within
/// the y–z plane (y and a) × (1 − δ), between the planes × √(1 − δ²) (which keeps a symmetric
/// positive-definite stiffness so). Nothing for δ = 0 (bit for bit).
pub fn apply_anisotropy(r: &mut StationaryRotor, delta: f64) {
    if delta == 0.0 {
        return;
    }
    let n = r.ndof();
    let mut f = vec![1.0; n];
    for node in &r.nodes {
        f[node.translation[0]] = 1.0 + delta;
        f[node.translation[1]] = 1.0 - delta;
        if let Some([a, b]) = node.tilt {
            f[a] = 1.0 - delta;
            f[b] = 1.0 + delta;
        }
    }
    for i in 0..n {
        for j in 0..n {
            let s = if f[i] == f[j] {
                f[i]
            } else {
                (f[i] * f[j]).sqrt()
            };
            r.stiffness[i * n + j] *= s;
        }
    }
}

/// The column map of a signed permutation S: entry j is `(k, c)` with `S_kj = c`.
fn inverse(s: &[Option<(usize, f64)>]) -> Vec<Option<(usize, f64)>> {
    let mut inv = vec![None; s.len()];
    for (k, sk) in s.iter().enumerate() {
        if let Some((j, c)) = sk {
            inv[*j] = Some((k, *c));
        }
    }
    inv
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

impl StationaryRotor {
    /// A checked rotor from its stationary-frame matrices (row-major n × n; `damping`,
    /// `damping_rotating`, `gyroscopic` empty for none) and nodes (module docs).
    ///
    /// # Errors
    /// [`AbbError::InvalidOption`] naming the matrix (`M`, `K`, `C`, `C_rot`, `G`) or `nodes`
    /// and what is wrong: a shape, a non-finite entry, `M` not symmetric positive definite,
    /// `K`/`C`/`C_rot` not symmetric or `G` not skew (with the size of the violation), a
    /// coordinate in no pair or in two, or a matrix that does not commute with the rotation of
    /// a node's pair (not axisymmetric: the matrix, the node and the relative size).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        coords: Vec<String>,
        mass: Vec<f64>,
        stiffness: Vec<f64>,
        damping: Vec<f64>,
        damping_rotating: Vec<f64>,
        gyroscopic: Vec<f64>,
        nodes: Vec<Node>,
        polar_inertia: Option<f64>,
    ) -> Result<StationaryRotor> {
        let n = coords.len();
        if n == 0 {
            return Err(AbbError::option(
                "M",
                "0 x 0",
                "a rotor needs at least one coordinate",
            ));
        }
        let full = |name: &str, v: Vec<f64>| -> Result<Vec<f64>> {
            if v.is_empty() {
                return Ok(vec![0.0; n * n]);
            }
            if v.len() != n * n {
                return Err(AbbError::option(
                    name,
                    format!("{} entries", v.len()),
                    format!("must be {n} x {n} (the size of M)"),
                ));
            }
            if let Some((i, x)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
                return Err(AbbError::option(
                    format!("{name}[{}, {}]", i / n, i % n),
                    x,
                    "must be finite",
                ));
            }
            Ok(v)
        };
        if mass.len() != n * n {
            return Err(AbbError::option(
                "M",
                format!("{} entries", mass.len()),
                format!("must be {n} x {n} ({n} coordinates)"),
            ));
        }
        let r = StationaryRotor {
            mass: full("M", mass)?,
            stiffness: full("K", stiffness)?,
            damping: full("C", damping)?,
            damping_rotating: full("C_rot", damping_rotating)?,
            gyroscopic: full("G", gyroscopic)?,
            coords,
            nodes,
            polar_inertia,
        };
        r.check()?;
        Ok(r)
    }

    /// Number of coordinates.
    pub fn ndof(&self) -> usize {
        self.coords.len()
    }

    fn check(&self) -> Result<()> {
        let n = self.ndof();
        if let Some(j) = self.polar_inertia
            && !(j.is_finite() && j >= 0.0)
        {
            return Err(AbbError::option(
                "polar_inertia",
                j,
                "must be finite and >= 0 kg*m^2",
            ));
        }
        // the pairs cover every coordinate exactly once
        let mut owner: Vec<Option<usize>> = vec![None; n];
        for (k, node) in self.nodes.iter().enumerate() {
            let mut pairs = vec![node.translation];
            pairs.extend(node.tilt);
            for pair in pairs {
                for &i in &pair {
                    if i >= n {
                        return Err(AbbError::option(
                            format!("nodes[{k}]"),
                            &node.name,
                            format!("coordinate {i} does not exist (the matrices are {n} x {n})"),
                        ));
                    }
                    if let Some(other) = owner[i] {
                        return Err(AbbError::option(
                            format!("nodes[{k}]"),
                            &node.name,
                            format!("coordinate {i} is already in a pair of nodes[{other}]"),
                        ));
                    }
                    owner[i] = Some(k);
                }
            }
        }
        if let Some(i) = owner.iter().position(Option::is_none) {
            return Err(AbbError::option(
                "nodes",
                format!("coordinate {i} ({})", self.coords[i]),
                "is in no node's pair: every coordinate must be a node's x, y or tilt (give the \
                 lateral coordinates only)",
            ));
        }
        let at = |v: &[f64], i: usize, j: usize| v[i * n + j];
        // K and C may be non-symmetric: cross-coupled bearings (kxy ≠ kyx)
        for (name, v, sign) in [
            ("M", &self.mass, 1.0),
            ("C_rot", &self.damping_rotating, 1.0),
            ("G", &self.gyroscopic, -1.0),
        ] {
            let scale = max_abs(v);
            let mut worst = (0.0f64, 0, 0);
            for i in 0..n {
                for j in 0..n {
                    let d = (at(v, i, j) - sign * at(v, j, i)).abs();
                    if d > worst.0 {
                        worst = (d, i, j);
                    }
                }
            }
            if worst.0 > STRUCTURE_TOL * scale {
                return Err(AbbError::option(
                    name,
                    format!(
                        "entries [{}, {}] and [{}, {}]",
                        worst.1, worst.2, worst.2, worst.1
                    ),
                    format!(
                        "must be {} (relative violation {:.3e})",
                        if sign > 0.0 {
                            "symmetric"
                        } else {
                            "skew-symmetric"
                        },
                        worst.0 / scale
                    ),
                ));
            }
        }
        let m = nalgebra::DMatrix::from_row_slice(n, n, &self.mass);
        if m.clone().cholesky().is_none() {
            return Err(AbbError::option(
                "M",
                "(matrix)",
                "must be positive definite (its Cholesky factorization fails)",
            ));
        }
        // axisymmetry of the rotor itself: M, C_rot and G commute with the generator S of the
        // pairs' rotation (K and C, the supports, may not: they are split, module docs)
        for (name, v) in [
            ("M", &self.mass),
            ("C_rot", &self.damping_rotating),
            ("G", &self.gyroscopic),
        ] {
            let scale = max_abs(v);
            let (worst, where_) = self.commutator(v);
            if scale > 0.0 && worst > STRUCTURE_TOL * scale {
                let node = self
                    .nodes
                    .iter()
                    .position(|nd| {
                        nd.translation.contains(&where_)
                            || nd.tilt.is_some_and(|t| t.contains(&where_))
                    })
                    .unwrap_or(0);
                return Err(AbbError::option(
                    name,
                    format!("at node {node} ({})", self.nodes[node].name),
                    format!(
                        "is not axisymmetric: it does not commute with the rotation of the node's \
                         pairs (relative size {:.3e}); only the supports (K and C) may be \
                         anisotropic: an anisotropic mass, rotating damping or gyroscopic matrix \
                         (a rotor that is not round) is not supported",
                        worst / scale
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The largest entry of `S A − A S` and its row (0 for an axisymmetric `A`).
    fn commutator(&self, a: &[f64]) -> (f64, usize) {
        let n = self.ndof();
        let s = self.generator();
        let inv = inverse(&s);
        let (mut worst, mut where_) = (0.0f64, 0);
        for i in 0..n {
            for j in 0..n {
                // (S A − A S)_ij with S one entry per row and column
                let sa = s[i].map_or(0.0, |(p, c)| c * a[p * n + j]);
                let as_ = inv[j].map_or(0.0, |(k, c)| a[i * n + k] * c);
                let d = (sa - as_).abs();
                if d > worst {
                    worst = d;
                    where_ = i;
                }
            }
        }
        (worst, where_)
    }

    /// The split of a support matrix `A = A_c + A_a` into the part that commutes with S
    /// (`A_c = (A − S A S)/2`, unchanged in the spinning frame) and the part that anticommutes
    /// (`A_a = (A + S A S)/2`, which turns with 2θ: `R(θ)ᵀ A_a R(θ) = A_a R(2θ)`), or `None`
    /// when `A` is axisymmetric to [`STRUCTURE_TOL`] (then it is used as it is, bit for bit).
    fn split(&self, a: &[f64]) -> Option<(Vec<f64>, Vec<f64>)> {
        let scale = max_abs(a);
        if scale == 0.0 || self.commutator(a).0 <= STRUCTURE_TOL * scale {
            return None;
        }
        let n = self.ndof();
        let s = self.generator();
        let inv = inverse(&s);
        let mut ac = vec![0.0; n * n];
        let mut aa = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                // (S A S)_ij = c_i A[p_i, l] c_l with s[i] = (p_i, c_i), S_lj = c_l
                let sas = match (s[i], inv[j]) {
                    (Some((p, ci)), Some((l, cl))) => ci * a[p * n + l] * cl,
                    _ => 0.0,
                };
                let x = a[i * n + j];
                ac[i * n + j] = 0.5 * (x - sas);
                aa[i * n + j] = 0.5 * (x + sas);
            }
        }
        Some((ac, aa))
    }

    /// Whether the supports are anisotropic (K or C not axisymmetric beyond [`STRUCTURE_TOL`]):
    /// the spinning-frame equations are then time-periodic.
    pub fn is_anisotropic(&self) -> bool {
        self.split(&self.stiffness).is_some() || self.split(&self.damping).is_some()
    }

    /// The generator S of the pairs' rotation as a sparse map: row i of S has one entry,
    /// `(column, coefficient)`: (S q)_x = −q_y, (S q)_y = q_x per pair.
    fn generator(&self) -> Vec<Option<(usize, f64)>> {
        let mut s = vec![None; self.ndof()];
        for node in &self.nodes {
            for [u, v] in std::iter::once(node.translation).chain(node.tilt) {
                s[u] = Some((v, -1.0));
                s[v] = Some((u, 1.0));
            }
        }
        s
    }

    /// The translation pairs whose mass rows couple to nothing outside the pair (a lumped mass
    /// `m I` at the node): the model generates their spinning-frame kinematics (frame pairs).
    fn frame_pairs(&self) -> Vec<[usize; 2]> {
        let n = self.ndof();
        let m = |i: usize, j: usize| self.mass[i * n + j];
        self.nodes
            .iter()
            .map(|nd| nd.translation)
            .filter(|&[u, v]| {
                (0..n).all(|j| j == u || (m(u, j) == 0.0 && m(j, u) == 0.0))
                    && (0..n).all(|j| j == v || (m(v, j) == 0.0 && m(j, v) == 0.0))
                    && m(u, u) == m(v, v)
            })
            .collect()
    }

    /// The rotor in the spinning frame (module docs). Translation pairs with a lumped mass become
    /// frame pairs (the model generates their Coriolis, centripetal and Euler terms and lets the
    /// stationary damping see their absolute velocity); for every other pair the terms are written
    /// into the matrices. With `S = S_f + S_o` (frame pairs, other pairs): `C_s = C`,
    /// `C0 = C_rot`, `C1 = 2 M S_o + G`, `K0 = K`, `K1 = C S_o`, `K2 = M S_o² + G S`,
    /// `E = M S_o + G/2` — for the built-in rotors exactly their hand-written matrices.
    ///
    /// # Errors
    /// Never for a checked rotor (the result is validated anyway).
    pub fn to_spinning(&self) -> Result<LinearRotor> {
        let lr = self.clone().into_spinning();
        lr.validate()?;
        Ok(lr)
    }

    /// [`StationaryRotor::to_spinning`] taking the rotor (its vectors move into the result
    /// instead of being copied: the built-in rotors are converted once per parameter set, a
    /// map row) and without the final validation, which [`crate::Model`]'s constructor does.
    pub fn into_spinning(self) -> LinearRotor {
        self.into_spinning_named("matrices")
    }

    /// [`StationaryRotor::into_spinning`] with the rotor's name (the built-in rotors' names).
    /// Written for the per-row cost of a map (a built-in rotor is converted once per row): the
    /// generator is applied as the signed permutation it is, into five new matrices, with no
    /// intermediate product kept.
    pub(crate) fn into_spinning_named(mut self, name: &str) -> LinearRotor {
        let n = self.ndof();
        // anisotropic supports: the commuting parts take today's path, the anticommuting
        // parts turn with 2θ (module docs)
        let mut stiffness_aniso = vec![];
        let mut damping_aniso = vec![];
        if let Some((kc, ka)) = self.split(&self.stiffness) {
            self.stiffness = kc;
            stiffness_aniso = ka;
        }
        if let Some((cc, ca)) = self.split(&self.damping) {
            self.damping = cc;
            damping_aniso = ca;
        }
        let frame = self.frame_pairs();
        let s = self.generator();
        let in_frame = |k: usize| frame.iter().any(|p| p.contains(&k));
        // S_o: S without the frame pairs' entries
        let s_o = |k: usize| if in_frame(k) { None } else { s[k] };
        // out (+)= A T for the signed permutation T (row k of T: one entry (j, c)): column j of
        // A T is c times column k of A
        let apply = |a: &[f64], t: &dyn Fn(usize) -> Option<(usize, f64)>, out: &mut [f64]| {
            for k in 0..n {
                if let Some((j, c)) = t(k) {
                    for i in 0..n {
                        out[i * n + j] += a[i * n + k] * c;
                    }
                }
            }
        };
        let zeros = || {
            let mut v = Vec::with_capacity(n * n);
            v.resize(n * n, 0.0);
            v
        };
        let mut ms = zeros();
        apply(&self.mass, &s_o, &mut ms);
        // K2 = M S_o² + G S
        let mut k2 = zeros();
        apply(&self.gyroscopic, &|k| s[k], &mut k2);
        apply(&ms, &s_o, &mut k2);
        let mut stiffness_omega = zeros();
        apply(&self.damping, &s_o, &mut stiffness_omega);
        // E = M S_o + G/2, C1 = 2 M S_o + G (into G's own storage)
        let euler: Vec<f64> = ms
            .iter()
            .zip(&self.gyroscopic)
            .map(|(x, g)| x + 0.5 * g)
            .collect();
        for (g, x) in self.gyroscopic.iter_mut().zip(&ms) {
            *g += 2.0 * x;
        }
        LinearRotor {
            name: name.into(),
            coords: self.coords,
            mass: self.mass,
            frame_pairs: frame,
            damping_stationary: self.damping,
            damping: self.damping_rotating,
            gyroscopic: self.gyroscopic,
            stiffness: self.stiffness,
            stiffness_omega,
            stiffness_omega2: k2,
            euler,
            nodes: self.nodes,
            polar_inertia: self.polar_inertia,
            stiffness_aniso,
            damping_aniso,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::rotors::{jeffcott, rigid_two_plane, stodola_green};
    use crate::params::{Param, Params, RotorKind};

    /// Every entry by value (Debug prints every float exactly, in its shortest round-trip
    /// form) with the sign of a zero left out: the hand-written C1 = ±(J_z − 2J) of the paper's
    /// disk was −0.0 below the diagonal where J_z = 2J; the conversion gives +0.0 (x − x), which
    /// changes no result (the golden test).
    fn bits(r: &LinearRotor) -> String {
        format!("{r:?}")
            .replace("-0.0,", "0.0,")
            .replace("-0.0]", "0.0]")
    }

    /// The built-in rotors written once as stationary-frame matrices give, through the
    /// conversion, exactly their hand-written spinning-frame matrices (every entry's value; see
    /// `bits`), for several parameter sets, J_z ≠ 2J (ERRATA 8) among them.
    #[test]
    fn cross_method_presets_stationary_equal_hand_written_bit_for_bit() {
        let mut p = Params::paper();
        for (i, (jz, ct, cr)) in [(0.5, 0.01, 0.01), (0.71, 0.03, 0.0), (0.2, 0.0, 0.05)]
            .iter()
            .enumerate()
        {
            p = p
                .with(Param::PolarInertiaRatio, *jz)
                .and_then(|q| q.with(Param::ZetaT, *ct))
                .and_then(|q| q.with(Param::ZetaR, *cr))
                .and_then(|q| q.with(Param::LengthRatio, 1.0 + 0.37 * i as f64))
                .expect("valid");
            let sg = stodola_green::stationary(&p).to_spinning().expect("sg");
            let mut want = stodola_green::rotor_reference(&p);
            want.name = "matrices".into();
            assert_eq!(bits(&sg), bits(&want));
            let pj = p.with_rotor(RotorKind::Jeffcott);
            let jf = jeffcott::stationary(&pj).to_spinning().expect("jeffcott");
            let mut want = jeffcott::rotor_reference(&pj);
            want.name = "matrices".into();
            assert_eq!(bits(&jf), bits(&want));
        }
        for (eps, chi, beta) in [(0.005, 0.004, 0.7), (0.0, 0.0, 0.0)] {
            let p = Params::rodrigues_2011(0.01, eps, chi, beta, 0.01, 2.0).expect("valid");
            let r = rigid_two_plane::TwoPlaneRotor::of(&p);
            let two = rigid_two_plane::stationary(&r)
                .to_spinning()
                .expect("two-plane");
            let mut want = rigid_two_plane::linear_rotor_reference(&r);
            want.name = "matrices".into();
            assert_eq!(bits(&two), bits(&want));
        }
    }

    /// Refusals at the door: a non-axisymmetric support, a non-symmetric stiffness, an indefinite
    /// mass, a coordinate in no pair, each naming what is wrong.
    #[test]
    fn hostile_matrices_are_refused_naming_what_is_wrong() {
        let p = Params::paper();
        let ok = stodola_green::stationary(&p);
        let remake = |f: &dyn Fn(&mut StationaryRotor)| {
            let mut r = ok.clone();
            f(&mut r);
            StationaryRotor::new(
                r.coords,
                r.mass,
                r.stiffness,
                r.damping,
                r.damping_rotating,
                r.gyroscopic,
                r.nodes,
                r.polar_inertia,
            )
        };
        assert!(remake(&|_| {}).is_ok());
        let name = |e: AbbError| match e {
            AbbError::InvalidOption { name, rule, .. } => (name, rule),
            other => panic!("expected InvalidOption, got {other:?}"),
        };
        // kxx != kyy: anisotropic supports, accepted and split (module docs); a cross-coupled
        // (non-symmetric) K too
        let aniso = remake(&|r| r.stiffness[0] *= 1.1).expect("anisotropic supports");
        assert!(aniso.is_anisotropic());
        let lr = aniso.to_spinning().expect("spinning");
        assert!(lr.is_anisotropic() && lr.damping_aniso.is_empty());
        assert!(remake(&|r| r.stiffness[1] = 1.0).is_ok());
        assert!(!ok.is_anisotropic());
        // an anisotropic mass (a rotor that is not round) is refused, naming the node
        let (n, rule) = name(remake(&|r| r.mass[0] *= 1.1).unwrap_err());
        assert_eq!(n, "M");
        assert!(
            rule.contains("not axisymmetric") && rule.contains("e-"),
            "{rule}"
        );
        let (n, _) = name(remake(&|r| r.mass[10] = -1.0).unwrap_err());
        assert_eq!(n, "M");
        let (n, _) = name(remake(&|r| r.gyroscopic[14] = 1.0).unwrap_err());
        assert_eq!(n, "G");
        let (n, _) = name(remake(&|r| r.nodes[0].tilt = None).unwrap_err());
        assert_eq!(n, "nodes");
        let (n, _) = name(remake(&|r| r.stiffness[3] = f64::NAN).unwrap_err());
        assert!(n.starts_with("K["), "{n}");
        let (n, _) = name(remake(&|r| r.damping.truncate(3)).unwrap_err());
        assert_eq!(n, "C");
    }
}
