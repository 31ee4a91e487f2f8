//! A finite-element beam rotor (tests, benchmarks, examples): a uniform Euler–Bernoulli shaft
//! of `n_nodes − 1` elements, one rigid disk on a node (mass, transverse and polar inertia, its
//! gyroscopic term) and two isotropic bearings (stiffness and damping on the node's x, y), given
//! as stationary-frame matrices ([`StationaryRotor`]) the way a finite-element code gives them.
//!
//! # Coordinates and convention
//!
//! Per node `(x, y, a, b)`, in this order (node k's coordinates are 4k … 4k + 3): translations
//! x, y (m) and tilts a about x, b about y (rad), the convention of [`StationaryRotor`] and of
//! ROSS: a point of the node's plane at axial distance z moves by (z·b, −z·a), so the slopes of
//! the deflection curve are dx/dz = b and dy/dz = −a. The x–z plane uses the beam element on
//! (x_i, b_i, x_j, b_j), the y–z plane the same element on (y_i, −a_i, y_j, −a_j); the rotor is
//! therefore axisymmetric (every matrix commutes with the rotation of every pair).
//!
//! # Matrices (SI)
//!
//! Element of length l, bending stiffness EI, mass per length ρA (consistent mass, no shear, no
//! rotary inertia of the shaft, no shaft gyroscopics):
//!
//! ```text
//! K_e = EI/l³ [[12, 6l, −12, 6l], [6l, 4l², −6l, 2l²], [−12, −6l, 12, −6l], [6l, 2l², −6l, 4l²]]
//! M_e = ρAl/420 [[156, 22l, 54, −13l], [22l, 4l², 13l, −3l²], [54, 13l, 156, −22l], [−13l, −3l², −22l, 4l²]]
//! ```
//!
//! The disk adds `m_d` on x, y and `I_d` on a, b and the gyroscopic `G[a, b] = I_p`,
//! `G[b, a] = −I_p` (the term Ω G q̇ of the stationary-frame equations, as the paper's rotor);
//! each bearing adds `k_b` to K and `c_b` to C on its node's x, y. Optional shaft material
//! damping `C_rot = β K_shaft` (rotating with the shaft).

use super::stationary::StationaryRotor;
use crate::error::{AbbError, Result};
use crate::model::rotor::Node;

/// A finite-element beam rotor (module docs). SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FeBeam {
    /// Number of nodes (≥ 2); the rotor has 4 · `n_nodes` coordinates.
    pub n_nodes: usize,
    /// Shaft length, m.
    pub length: f64,
    /// Shaft diameter (solid), m.
    pub diameter: f64,
    /// Young's modulus, Pa.
    pub young: f64,
    /// Density, kg/m³.
    pub density: f64,
    /// Node of the disk.
    pub disk_node: usize,
    /// Disk mass, kg.
    pub disk_mass: f64,
    /// Disk transverse moment of inertia, kg·m².
    pub disk_transverse: f64,
    /// Disk polar moment of inertia, kg·m².
    pub disk_polar: f64,
    /// The two bearing nodes.
    pub bearing_nodes: [usize; 2],
    /// Bearing stiffness (each, isotropic), N/m.
    pub bearing_stiffness: f64,
    /// Bearing damping (each, isotropic, on absolute velocities), N·s/m.
    pub bearing_damping: f64,
    /// Material damping factor β of the shaft, s: `C_rot = β K_shaft` (0: none).
    pub material_damping: f64,
}

impl FeBeam {
    /// A steel shaft of 1 m, 50 mm diameter, with `n_nodes` nodes, a steel disk of 350 mm
    /// diameter and 70 mm thickness (52.6 kg) at the middle node and bearings
    /// (k = 2·10⁷ N/m, c = 500 N·s/m) at the two end nodes; no material damping.
    pub fn steel(n_nodes: usize) -> FeBeam {
        let (rho, r, h) = (7810.0, 0.175, 0.07);
        let m = rho * std::f64::consts::PI * r * r * h;
        FeBeam {
            n_nodes,
            length: 1.0,
            diameter: 0.05,
            young: 211e9,
            density: rho,
            disk_node: n_nodes / 2,
            disk_mass: m,
            disk_transverse: m * (3.0 * r * r + h * h) / 12.0,
            disk_polar: m * r * r / 2.0,
            bearing_nodes: [0, n_nodes.saturating_sub(1)],
            bearing_stiffness: 2e7,
            bearing_damping: 500.0,
            material_damping: 0.0,
        }
    }

    /// The steel rotor of [`FeBeam::steel`] with (about) `dof` rotor coordinates: the node count
    /// `max(2, round(dof / 4))`.
    pub fn steel_with_dof(dof: usize) -> FeBeam {
        FeBeam::steel(((dof + 2) / 4).max(2))
    }

    /// Number of rotor coordinates, 4 · `n_nodes`.
    pub fn ndof(&self) -> usize {
        4 * self.n_nodes
    }

    /// The stationary-frame matrices (module docs), checked by [`StationaryRotor::new`].
    ///
    /// # Errors
    /// [`AbbError::InvalidOption`] for fewer than two nodes, a disk or bearing node out of
    /// range, two bearings on one node, or a non-positive size or material constant; the
    /// errors of [`StationaryRotor::new`].
    pub fn rotor(&self) -> Result<StationaryRotor> {
        let nn = self.n_nodes;
        if nn < 2 {
            return Err(AbbError::option("n_nodes", nn, "must be at least 2"));
        }
        for (name, k) in [
            ("disk_node", self.disk_node),
            ("bearing_nodes[0]", self.bearing_nodes[0]),
            ("bearing_nodes[1]", self.bearing_nodes[1]),
        ] {
            if k >= nn {
                return Err(AbbError::option(
                    name,
                    k,
                    format!("must be a node 0 … {}", nn - 1),
                ));
            }
        }
        if self.bearing_nodes[0] == self.bearing_nodes[1] {
            return Err(AbbError::option(
                "bearing_nodes",
                format!("{:?}", self.bearing_nodes),
                "the two bearings must be on different nodes",
            ));
        }
        for (name, v) in [
            ("length", self.length),
            ("diameter", self.diameter),
            ("young", self.young),
            ("density", self.density),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(AbbError::parameter(name, v, "must be finite and > 0"));
            }
        }
        for (name, v) in [
            ("disk_mass", self.disk_mass),
            ("disk_transverse", self.disk_transverse),
            ("disk_polar", self.disk_polar),
            ("bearing_stiffness", self.bearing_stiffness),
            ("bearing_damping", self.bearing_damping),
            ("material_damping", self.material_damping),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(AbbError::parameter(name, v, "must be finite and >= 0"));
            }
        }
        let n = 4 * nn;
        let (mut m, mut k) = (vec![0.0; n * n], vec![0.0; n * n]);
        let (mut c, mut g) = (vec![0.0; n * n], vec![0.0; n * n]);
        let l = self.length / (nn - 1) as f64;
        let area = std::f64::consts::PI * self.diameter * self.diameter / 4.0;
        let ei = self.young * area * self.diameter * self.diameter / 16.0;
        let rho_a = self.density * area;
        let ke = {
            let f = ei / (l * l * l);
            [
                [12.0, 6.0 * l, -12.0, 6.0 * l],
                [6.0 * l, 4.0 * l * l, -6.0 * l, 2.0 * l * l],
                [-12.0, -6.0 * l, 12.0, -6.0 * l],
                [6.0 * l, 2.0 * l * l, -6.0 * l, 4.0 * l * l],
            ]
            .map(|r| r.map(|v| v * f))
        };
        let me = {
            let f = rho_a * l / 420.0;
            [
                [156.0, 22.0 * l, 54.0, -13.0 * l],
                [22.0 * l, 4.0 * l * l, 13.0 * l, -3.0 * l * l],
                [54.0, 13.0 * l, 156.0, -22.0 * l],
                [-13.0 * l, -3.0 * l * l, -22.0 * l, 4.0 * l * l],
            ]
            .map(|r| r.map(|v| v * f))
        };
        for e in 0..nn - 1 {
            let (i, j) = (4 * e, 4 * (e + 1));
            // x–z plane on (x_i, b_i, x_j, b_j); y–z plane on (y_i, −a_i, y_j, −a_j)
            let planes = [
                [(i, 1.0), (i + 3, 1.0), (j, 1.0), (j + 3, 1.0)],
                [(i + 1, 1.0), (i + 2, -1.0), (j + 1, 1.0), (j + 2, -1.0)],
            ];
            for dofs in planes {
                for (r, &(p, sp)) in dofs.iter().enumerate() {
                    for (s, &(q, sq)) in dofs.iter().enumerate() {
                        k[p * n + q] += sp * sq * ke[r][s];
                        m[p * n + q] += sp * sq * me[r][s];
                    }
                }
            }
        }
        let c_rot: Vec<f64> = if self.material_damping > 0.0 {
            k.iter().map(|v| v * self.material_damping).collect()
        } else {
            Vec::new()
        };
        let d = 4 * self.disk_node;
        m[d * n + d] += self.disk_mass;
        m[(d + 1) * n + d + 1] += self.disk_mass;
        m[(d + 2) * n + d + 2] += self.disk_transverse;
        m[(d + 3) * n + d + 3] += self.disk_transverse;
        g[(d + 2) * n + d + 3] += self.disk_polar;
        g[(d + 3) * n + d + 2] -= self.disk_polar;
        for b in self.bearing_nodes {
            for t in [4 * b, 4 * b + 1] {
                k[t * n + t] += self.bearing_stiffness;
                c[t * n + t] += self.bearing_damping;
            }
        }
        let coords = (0..nn)
            .flat_map(|i| ["x", "y", "a", "b"].map(|s| format!("{s}{i}")))
            .collect();
        let nodes = (0..nn)
            .map(|i| Node {
                name: format!("node {i}"),
                translation: [4 * i, 4 * i + 1],
                tilt: Some([4 * i + 2, 4 * i + 3]),
            })
            .collect();
        let polar = self.disk_polar + rho_a * self.length * self.diameter * self.diameter / 8.0;
        StationaryRotor::new(coords, m, k, c, c_rot, g, nodes, Some(polar))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    /// Undamped natural frequencies (rad/s) of the rotor at rest: √ of the generalized
    /// symmetric eigenvalues K φ = ω² M φ (Cholesky of M).
    fn frequencies(r: &StationaryRotor) -> Vec<f64> {
        let n = r.ndof();
        let m = DMatrix::from_row_slice(n, n, &r.mass);
        let k = DMatrix::from_row_slice(n, n, &r.stiffness);
        let l = m.cholesky().expect("spd").l();
        let li = l.clone().try_inverse().expect("regular");
        let a = &li * k * li.transpose();
        let a = (&a + a.transpose()) * 0.5;
        let mut w: Vec<f64> = a
            .symmetric_eigen()
            .eigenvalues
            .iter()
            .map(|v| v.max(0.0).sqrt())
            .collect();
        w.sort_by(f64::total_cmp);
        w
    }

    /// Analytic: a uniform shaft on stiff bearings at its ends, without the disk, is a pinned
    /// beam, ω_k = (kπ/L)² √(EI/ρA); the FE model (x and y planes: each frequency twice)
    /// converges to the first two to 1e-4 with 30 elements.
    #[test]
    fn analytic_pinned_beam_frequencies() {
        let mut b = FeBeam::steel(31);
        b.disk_mass = 0.0;
        b.disk_transverse = 0.0;
        b.disk_polar = 0.0;
        b.bearing_stiffness = 1e14;
        let w = frequencies(&b.rotor().expect("valid"));
        let area = std::f64::consts::PI * b.diameter * b.diameter / 4.0;
        let ei = b.young * area * b.diameter * b.diameter / 16.0;
        for kk in 1..=2 {
            let exact = (kk as f64 * std::f64::consts::PI / b.length).powi(2)
                * (ei / (b.density * area)).sqrt();
            for w in &w[2 * (kk - 1)..2 * kk] {
                assert!(
                    ((w - exact) / exact).abs() < 1e-4,
                    "mode {kk}: {w} vs {exact}"
                );
            }
        }
    }

    /// The sizes of the issue (20, 100, 400 rotor coordinates) build and pass the door's checks
    /// (symmetry, positive-definite M, axisymmetry).
    #[test]
    fn fe_sizes_pass_the_door() {
        for dof in [20, 100, 400] {
            let b = FeBeam::steel_with_dof(dof);
            assert_eq!(b.ndof(), dof);
            let s = b.system(2, 5e-3, 300.0).expect("valid");
            assert_eq!(s.model().expect("model").rotor_ndof(), dof);
        }
        assert!(FeBeam::steel(1).rotor().is_err());
    }
}
