//! The parameter set in other forms for the analyses: its non-dimensional twin
//! ([`Params::nondimensional`]) and [`ParamSweep`], one parameter set for many values of one
//! parameter (a map row), bit for bit [`Params::with`] with the value-independent work done once.

use super::validate::all_pass;
use super::{Dimensional, Param, Params, omega0_of};
use crate::error::Result;

impl Params {
    /// The same system in the units mass = M, length = R, time = 1/ω0. Its ω0 is 1, its
    /// eigenvalues are λ/ω0 and its lengths are lengths/R; angles are unchanged. Stability
    /// analyses work on this scaled problem (entries of order one instead of 1e-3 … 1e5).
    pub fn nondimensional(&self) -> Params {
        let d = &self.d;
        let w0 = self.omega0();
        let (mm, rr) = (d.mass_rotor, d.radius);
        let l = d.length / rr;
        Params {
            d: Dimensional {
                mass_rotor: 1.0,
                mass_ball: d.mass_ball / mm,
                radius: 1.0,
                length: l,
                // EI/(M R^3 ω0^2) = L^3/(12 R^3), exactly what makes ω0 = 1.
                ei: l * l * l / 12.0,
                j: d.j / (mm * rr * rr),
                jz: d.jz / (mm * rr * rr),
                eccentricity: d.eccentricity / rr,
                drag: d.drag / (mm * rr * rr * w0),
                c_t: d.c_t / (mm * w0),
                c_r: d.c_r / (mm * rr * rr * w0),
                omega: d.omega / w0,
                n_balls: d.n_balls,
            },
            rotor: self.rotor,
            ext: self.ext,
        }
    }

    /// [`Params::with`] of `p` for many values (a map row): see [`ParamSweep`].
    ///
    /// ```
    /// use abbsim_core::{Param, Params};
    /// let row = Params::paper().with(Param::MassRatio, 0.02).unwrap();
    /// let sweep = row.sweep(Param::OmegaRatio);
    /// for w in [0.0, 0.3, 1.0, 4.9] {
    ///     assert_eq!(sweep.at(w).unwrap(), row.with(Param::OmegaRatio, w).unwrap());
    /// }
    /// assert_eq!(
    ///     sweep.at(-1.0).unwrap_err().to_string(),
    ///     row.with(Param::OmegaRatio, -1.0).unwrap_err().to_string()
    /// );
    /// ```
    pub fn sweep(&self, p: Param) -> ParamSweep {
        let omega = (p == Param::OmegaRatio)
            .then(|| self.omega_sweep())
            .flatten();
        ParamSweep {
            base: *self,
            param: p,
            omega,
        }
    }

    /// The value-independent parts of `with(OmegaRatio, ·)`, or None when its
    /// value-independent checks fail (then every value takes [`Params::with`]). They are the
    /// checks of `with` at ω/ω0 = 0, where every product with ω is 0 (or NaN if its factor is
    /// not finite, which fails at every value).
    fn omega_sweep(&self) -> Option<OmegaSweep> {
        let mut r = self.ratios();
        let current = r.omega_ratio;
        r.omega_ratio = 0.0;
        let rebuilt = Params::from_ratios(r).ok()?.d;
        let mut d = self.d;
        d.omega = rebuilt.omega;
        Params::new(d).ok()?;
        Some(OmegaSweep {
            current,
            omega0_rebuilt: omega0_of(rebuilt.ei, rebuilt.mass_rotor, rebuilt.length),
            omega0: self.omega0(),
            rebuilt: OmegaProducts::of(&rebuilt),
            own: OmegaProducts::of(&self.d),
        })
    }

    /// Whether `self` and `other` are equal, bit for bit, in every field but ω (the rotor and
    /// its rotor-specific slots included): then every quantity that does not involve ω is the
    /// same for both.
    pub fn same_but_omega(&self, other: &Params) -> bool {
        let (a, b) = (&self.d, &other.d);
        let same = |x: f64, y: f64| x.to_bits() == y.to_bits();
        same(a.mass_rotor, b.mass_rotor)
            && same(a.mass_ball, b.mass_ball)
            && same(a.radius, b.radius)
            && same(a.length, b.length)
            && same(a.ei, b.ei)
            && same(a.j, b.j)
            && same(a.jz, b.jz)
            && same(a.eccentricity, b.eccentricity)
            && same(a.drag, b.drag)
            && same(a.c_t, b.c_t)
            && same(a.c_r, b.c_r)
            && a.n_balls == b.n_balls
            && self.rotor == other.rotor
            && self.ext.iter().zip(&other.ext).all(|(x, y)| same(*x, *y))
    }
}

/// `base.with(param, v)` for many values `v` of one parameter, as along a row of a stability
/// map ([`Params::sweep`]): the same results and the same errors, bit for bit, with the work
/// that does not depend on `v` done once.
///
/// For `omega_ratio` (the x axis of every figure of the paper) [`Params::with`] rebuilds the
/// whole dimensional set from the ratios ([`Params::from_ratios`], three square roots) and
/// validates it twice ([`Params::new`], the ratio view again each time), only to copy ω into
/// `base`. Of all that only ω = v·ω0′ depends on v (ω0′ the ω0 of the rebuilt set, whose L is
/// (L/R)·R) and the checks that involve ω: v, ω and the two ω/ω0 finite and ≥ 0, and the
/// products with ω of each set (Mεω², mR²ω², (M + nm)ω², (J_z + J)ω², c_tω, mRω², c_rω, Dω),
/// formed with the same association as [`Params::new`] forms them. [`ParamSweep::at`] computes
/// those, and returns `base` with that ω when they all pass and the value-independent checks
/// passed once (they are the checks of `with` at ω/ω0 = 0); otherwise (an error, or a row whose
/// value-independent checks fail) it calls [`Params::with`] itself, so every error is
/// `with`'s. A value equal to `base`'s `omega_ratio` returns `base` unchanged, as `with` does.
/// Other parameters call [`Params::with`].
#[derive(Debug, Clone, Copy)]
pub struct ParamSweep {
    base: Params,
    param: Param,
    omega: Option<OmegaSweep>,
}

/// The value-independent parts of `with(OmegaRatio, ·)` (see [`ParamSweep`]).
#[derive(Debug, Clone, Copy)]
struct OmegaSweep {
    /// `base.ratios().omega_ratio`.
    current: f64,
    /// ω0 of the set that [`Params::from_ratios`] rebuilds, and of `base`.
    omega0_rebuilt: f64,
    omega0: f64,
    /// The coefficients of ω in the checks of the rebuilt set and of `base` (see
    /// [`OmegaProducts`]).
    rebuilt: OmegaProducts,
    own: OmegaProducts,
}

/// The factors of ω and ω² in the derived checks of [`Params::new`], associated as there:
/// `M·ε`, `m·R·R`, `M + n·m`, `J_z + J`, `c_t`, `m·R`, `c_r`, `D`.
#[derive(Debug, Clone, Copy)]
struct OmegaProducts {
    m_eps: f64,
    m_r2: f64,
    m_total: f64,
    j_sum: f64,
    c_t: f64,
    m_r: f64,
    c_r: f64,
    drag: f64,
}

impl OmegaProducts {
    fn of(d: &Dimensional) -> Self {
        OmegaProducts {
            m_eps: d.mass_rotor * d.eccentricity,
            m_r2: d.mass_ball * d.radius * d.radius,
            m_total: d.mass_rotor + d.n_balls as f64 * d.mass_ball,
            j_sum: d.jz + d.j,
            c_t: d.c_t,
            m_r: d.mass_ball * d.radius,
            c_r: d.c_r,
            drag: d.drag,
        }
    }

    /// Whether every ω-dependent derived check of [`Params::new`] passes at ω = `w` for the
    /// set with ω0 = `omega0` (each finite and ≥ 0).
    #[inline]
    fn pass(&self, w: f64, omega0: f64) -> bool {
        all_nonneg(&[
            w / omega0,
            self.m_eps * w * w,
            self.m_r2 * w * w,
            self.m_total * w * w,
            self.j_sum * w * w,
            self.c_t * w,
            self.m_r * w * w,
            self.c_r * w,
            self.drag * w,
        ])
    }
}

/// Whether every value is finite and ≥ 0: [`all_pass`] with `positive = false` throughout.
#[inline(always)]
fn all_nonneg<const N: usize>(vals: &[f64; N]) -> bool {
    all_pass(&vals.map(|v| ("", v, false)))
}

impl ParamSweep {
    /// `base.with(param, value)` (see the type's docs).
    ///
    /// # Errors
    /// Exactly those of [`Params::with`].
    #[inline]
    pub fn at(&self, value: f64) -> Result<Params> {
        if let Some(o) = &self.omega {
            if value == o.current {
                return Ok(self.base);
            }
            let w = value * o.omega0_rebuilt;
            if all_nonneg(&[value, w])
                && o.rebuilt.pass(w, o.omega0_rebuilt)
                && o.own.pass(w, o.omega0)
            {
                let mut p = self.base;
                p.d.omega = w;
                return Ok(p);
            }
        }
        self.base.with(self.param, value)
    }

    /// The parameters the values are set on.
    pub fn base(&self) -> &Params {
        &self.base
    }

    /// The parameter swept.
    pub fn param(&self) -> Param {
        self.param
    }
}
