//! Reliability of the parameter and equation-of-motion entry points (issue 8): hostile values
//! for every field, and property tests that every call returns a value or a typed error.

mod common;

use abbsim::Model;
use abbsim::eom::{Abb, mass_and_force};
use abbsim::{AbbError, Dimensional, MAX_BALLS, Param, Params, Ratios, RotorKind};
use proptest::prelude::*;

/// Values a typo or an extreme design study can produce.
const HOSTILE: [f64; 14] = [
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    -1.0,
    -0.0,
    0.0,
    -1e-300,
    1e-320, // subnormal
    f64::MIN_POSITIVE,
    1e-150,
    1e150,
    1e300,
    f64::MAX,
    -f64::MAX,
];

fn set(d: &mut Dimensional, p: Param, v: f64) {
    d.set(p, v).expect("a dimensional field");
}

/// A valid `Params` must give finite equations everywhere the state is finite.
fn equations_finite(p: &Params) -> bool {
    let d = p.ndof();
    let abb = Abb::new(p);
    let mut q = vec![0.0; d];
    q[0] = 1e-3 * p.radius();
    q[2] = 0.1;
    for (i, v) in q[4..].iter_mut().enumerate() {
        *v = i as f64;
    }
    let qd = vec![0.5; d];
    let (mut m, mut f) = (vec![0.0; d * d], vec![0.0; d]);
    abb.mass_force(&q, &qd, &mut m, &mut f);
    m.iter().chain(f.iter()).all(|v| v.is_finite())
}

#[test]
fn every_dimensional_field_against_hostile_values() {
    let mut tried = 0;
    for param in Param::ALL
        .iter()
        .copied()
        // the fields of Dimensional (rotor-specific slots are not: tests/rigid_two_plane.rs)
        .filter(|p| {
            matches!(p.spec().access, abbsim::params::Access::Dimensional { .. })
                && *p != Param::NBalls
        })
    {
        for &v in &HOSTILE {
            let mut d = Params::paper().dimensional();
            set(&mut d, param, v);
            tried += 1;
            match Params::new(d) {
                Ok(p) => {
                    // accepted: then it must be a legal value and usable downstream
                    assert!(v.is_finite() && v >= 0.0, "{param} = {v} accepted");
                    assert!(p.omega0().is_finite() && p.omega0() > 0.0);
                    assert!(equations_finite(&p), "{param} = {v}: non-finite equations");
                }
                Err(AbbError::Parameter { name, value, rule }) => {
                    assert!(
                        name.starts_with(param.name()) || name.contains("derived"),
                        "{param}: named {name}"
                    );
                    assert!(!rule.is_empty());
                    if name == param.name() {
                        assert!(value.to_bits() == v.to_bits() || (v.is_nan() && value.is_nan()));
                    }
                }
                Err(e) => panic!("{param} = {v}: unexpected error kind {e}"),
            }
            // the same through `with`
            let r = Params::paper().with(param, v);
            assert!(
                r.is_ok() == (Params::new(d).is_ok()),
                "{param} = {v}: with/new disagree"
            );
        }
    }
    for n in [0usize, 1, 2, 3, 50, MAX_BALLS, MAX_BALLS + 1, usize::MAX] {
        let mut d = Params::paper().dimensional();
        d.n_balls = n;
        tried += 1;
        let ok = Params::new(d).is_ok();
        // n_balls = 0 (the rotor without a balancer) is valid since issue 12
        assert_eq!(ok, (0..=MAX_BALLS).contains(&n), "n_balls = {n}");
    }
    // 0.0 is a valid count since issue 12 (replaced by another invalid value, -2.0)
    for v in [f64::NAN, -1.0, -2.0, 0.5, 2.5, 1e30, f64::INFINITY] {
        tried += 1;
        assert!(
            Params::paper().with(Param::NBalls, v).is_err(),
            "n_balls = {v}"
        );
    }
    // 12 fields x 14 values + 8 ball counts + 7 fractional counts
    assert_eq!(tried, 12 * 14 + 8 + 7);
}

#[test]
fn every_ratio_against_hostile_values() {
    for param in Param::ALL.iter().copied().filter(|p| p.is_ratio()) {
        for &v in &HOSTILE {
            match Params::paper().with(param, v) {
                Ok(p) => {
                    assert!(v.is_finite() && v >= 0.0, "{param} = {v} accepted");
                    assert!(equations_finite(&p), "{param} = {v}");
                }
                Err(AbbError::Parameter { name, .. }) => {
                    assert!(
                        name.starts_with(param.name()) || name.contains("derived"),
                        "{param}: {name}"
                    );
                }
                Err(e) => panic!("{param} = {v}: {e}"),
            }
        }
    }
}

#[test]
fn large_ball_count_is_bounded() {
    let p = Params::paper()
        .with(Param::NBalls, MAX_BALLS as f64)
        .expect("the maximum is allowed");
    assert!(equations_finite(&p));
    let d = p.ndof();
    let (m, f) = mass_and_force(&Model::new(&p), &vec![0.0; d], &vec![0.0; d]).expect("valid");
    assert_eq!((m.nrows(), f.len()), (d, d));
}

fn any_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -1e6f64..1e6,
        2 => (-300.0f64..300.0).prop_map(|e| 10f64.powf(e)),
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(0.0),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    /// Any inputs: a value or a typed Parameter error, never a panic; a valid result has
    /// finite derived quantities and finite equations.
    #[test]
    fn from_ratios_never_panics(
        w in any_f64(), mr in any_f64(), er in any_f64(), dr in any_f64(), zt in any_f64(),
        zr in any_f64(), lr in any_f64(), n in 0usize..8,
    ) {
        let r = Ratios { omega_ratio: w, mass_ratio: mr, eccentricity_ratio: er, drag_ratio: dr,
            zeta_t: zt, zeta_r: zr, length_ratio: lr, n_balls: n, ..Ratios::paper() };
        match Params::from_ratios(r) {
            Ok(p) => {
                prop_assert!(p.omega0().is_finite());
                prop_assert!(equations_finite(&p));
            }
            Err(AbbError::Parameter { .. }) => {}
            Err(e) => prop_assert!(false, "unexpected error {e}"),
        }
    }

    /// Relabelling the balls permutes the ball equations and leaves the rotor equations
    /// unchanged (to rounding of the reordered sums).
    #[test]
    fn ball_relabelling_permutes_the_equations(seed in 0u64..1_000_000, n in 1usize..6, shift in 1usize..6) {
        let mut rng = common::rng(seed);
        let p = common::random_params(&mut rng, n);
        let (q, qd, _) = common::random_state(&mut rng, &p);
        let perm: Vec<usize> = (0..n).map(|i| (i + shift) % n).collect();
        let mut q2 = q.clone();
        let mut qd2 = qd.clone();
        for (i, &j) in perm.iter().enumerate() {
            q2[4 + i] = q[4 + j];
            qd2[4 + i] = qd[4 + j];
        }
        let (m1, f1) = mass_and_force(&Model::new(&p), &q, &qd).expect("valid");
        let (m2, f2) = mass_and_force(&Model::new(&p), &q2, &qd2).expect("valid");
        let scale = f1.amax().max(1e-300);
        for k in 0..4 {
            prop_assert!((f1[k] - f2[k]).abs() <= 1e-12 * scale);
        }
        for (i, &j) in perm.iter().enumerate() {
            prop_assert!((f2[4 + i] - f1[4 + j]).abs() <= 1e-12 * scale);
            prop_assert_eq!(m2[(4 + i, 4 + i)], m1[(4 + j, 4 + j)]);
        }
    }
}

/// The validation of `Params::new`, `Params::from_ratios` and `Params::with` as it was before
/// its fast path (commit 5db27be, one named check after another), kept here as the reference
/// the fast path must reproduce: the same parameters bit for bit, the same first error.
mod reference {
    use abbsim::params::{Access, Domain, TABLE};
    use abbsim::{AbbError, Dimensional, MAX_BALLS, Param, Params, Ratios};

    type R<T> = Result<T, AbbError>;

    fn check(name: &str, value: f64, positive: bool) -> R<()> {
        if !value.is_finite() {
            return Err(AbbError::parameter(name, value, "must be finite"));
        }
        if positive && value <= 0.0 {
            return Err(AbbError::parameter(name, value, "must be > 0"));
        }
        if !positive && value < 0.0 {
            return Err(AbbError::parameter(name, value, "must be >= 0"));
        }
        Ok(())
    }

    fn check_domain(name: &str, value: f64, domain: Domain) -> R<()> {
        match domain {
            Domain::Positive => check(name, value, true),
            Domain::NonNegative => check(name, value, false),
            other => panic!("no field or ratio has domain {other:?}"),
        }
    }

    fn check_balls(n: usize) -> R<()> {
        if n > MAX_BALLS {
            return Err(AbbError::parameter(
                "n_balls",
                n as f64,
                format!("must be an integer from 0 to {MAX_BALLS}"),
            ));
        }
        Ok(())
    }

    fn omega0_of(ei: f64, mass_rotor: f64, length: f64) -> f64 {
        (12.0 * ei / (mass_rotor * length * length * length)).sqrt()
    }

    fn ratios(d: &Dimensional) -> Ratios {
        let omega0 = omega0_of(d.ei, d.mass_rotor, d.length);
        let l3 = d.length * d.length * d.length;
        Ratios {
            omega_ratio: d.omega / omega0,
            mass_ratio: d.mass_ball / d.mass_rotor,
            eccentricity_ratio: d.eccentricity / d.radius,
            drag_ratio: d.drag / (d.mass_ball * d.radius * d.radius * omega0),
            zeta_t: d.c_t / 4.0 * (l3 / (3.0 * d.mass_rotor * d.ei)).sqrt(),
            zeta_r: d.c_r / 4.0 * (d.length / (d.j * d.ei)).sqrt(),
            length_ratio: d.length / d.radius,
            inertia_ratio: d.j / (d.mass_rotor * d.radius * d.radius),
            polar_inertia_ratio: d.jz / (d.mass_rotor * d.radius * d.radius),
            mass_rotor: d.mass_rotor,
            radius: d.radius,
            ei: d.ei,
            n_balls: d.n_balls,
        }
    }

    pub fn new(d: &Dimensional) -> R<()> {
        for spec in &TABLE {
            if let (Access::Dimensional { get, .. }, false) =
                (spec.access, spec.domain == Domain::Count)
            {
                check_domain(spec.name, get(d), spec.domain)?;
            }
        }
        check_balls(d.n_balls)?;
        check(
            "omega0 (derived from EI, M, L)",
            omega0_of(d.ei, d.mass_rotor, d.length),
            true,
        )?;
        let r = ratios(d);
        check("omega_ratio (derived)", r.omega_ratio, false)?;
        check("mass_ratio (derived)", r.mass_ratio, true)?;
        check("eccentricity_ratio (derived)", r.eccentricity_ratio, false)?;
        check("drag_ratio (derived)", r.drag_ratio, false)?;
        check("zeta_t (derived)", r.zeta_t, false)?;
        check("zeta_r (derived)", r.zeta_r, false)?;
        check("length_ratio (derived)", r.length_ratio, true)?;
        check("inertia_ratio (derived)", r.inertia_ratio, true)?;
        check("polar_inertia_ratio (derived)", r.polar_inertia_ratio, true)?;
        let l = d.length;
        check("12 EI/L^3 (derived)", 12.0 * d.ei / (l * l * l), true)?;
        let w = d.omega;
        check(
            "M eps omega^2 (derived)",
            d.mass_rotor * d.eccentricity * w * w,
            false,
        )?;
        check(
            "m R^2 omega^2 (derived)",
            d.mass_ball * d.radius * d.radius * w * w,
            false,
        )?;
        check(
            "(M + n m) omega^2 (derived)",
            (d.mass_rotor + d.n_balls as f64 * d.mass_ball) * w * w,
            false,
        )?;
        check("(Jz + J) omega^2 (derived)", (d.jz + d.j) * w * w, false)?;
        check("4 EI/L (derived)", 4.0 * d.ei / l, true)?;
        check("c_t omega (derived)", d.c_t * w, false)?;
        check(
            "m R omega^2 (derived)",
            d.mass_ball * d.radius * w * w,
            false,
        )?;
        check("c_r omega (derived)", d.c_r * w, false)?;
        check("D omega (derived)", d.drag * w, false)?;
        Ok(())
    }

    pub fn from_ratios(r: &Ratios) -> R<Dimensional> {
        check("M", r.mass_rotor, true)?;
        check("R", r.radius, true)?;
        check("EI", r.ei, true)?;
        for spec in &TABLE {
            if let Access::Ratio { get, .. } = spec.access {
                check_domain(spec.name, get(r), spec.domain)?;
            }
        }
        check_balls(r.n_balls)?;
        let (mass_rotor, radius, ei) = (r.mass_rotor, r.radius, r.ei);
        let derived = |ratio: &str, given: f64, what: &str, v: f64, positive: bool| -> R<f64> {
            let ok = v.is_finite() && if positive { v > 0.0 } else { v >= 0.0 };
            if ok {
                Ok(v)
            } else {
                Err(AbbError::parameter(
                    ratio,
                    given,
                    format!(
                        "gives {what} = {v:e}, which must be finite and {}",
                        if positive { "> 0" } else { ">= 0" }
                    ),
                ))
            }
        };
        let (mr, lr, ir) = (r.mass_ratio, r.length_ratio, r.inertia_ratio);
        let mass_ball = derived("mass_ratio", mr, "m", mr * mass_rotor, true)?;
        let length = derived("length_ratio", lr, "L", lr * radius, true)?;
        let omega0 = derived(
            "length_ratio",
            lr,
            "omega0",
            omega0_of(ei, mass_rotor, length),
            true,
        )?;
        let mr2 = mass_rotor * radius * radius;
        let j = derived("inertia_ratio", ir, "J", ir * mr2, true)?;
        let pr = r.polar_inertia_ratio;
        let jz = derived("polar_inertia_ratio", pr, "Jz", pr * mr2, true)?;
        let unit_d = derived(
            "mass_ratio",
            mr,
            "m R^2 omega0",
            mass_ball * radius * radius * omega0,
            true,
        )?;
        let unit_ct = derived(
            "length_ratio",
            lr,
            "sqrt(3 M EI / L^3)",
            (3.0 * mass_rotor * ei / (length * length * length)).sqrt(),
            true,
        )?;
        let unit_cr = derived(
            "inertia_ratio",
            ir,
            "sqrt(J EI / L)",
            (j * ei / length).sqrt(),
            true,
        )?;
        let er = r.eccentricity_ratio;
        let eccentricity = derived("eccentricity_ratio", er, "eps", er * radius, false)?;
        let drag = derived(
            "drag_ratio",
            r.drag_ratio,
            "D",
            r.drag_ratio * unit_d,
            false,
        )?;
        let c_t = derived("zeta_t", r.zeta_t, "c_t", 4.0 * r.zeta_t * unit_ct, false)?;
        let c_r = derived("zeta_r", r.zeta_r, "c_r", 4.0 * r.zeta_r * unit_cr, false)?;
        let wr = r.omega_ratio;
        let omega = derived("omega_ratio", wr, "omega", wr * omega0, false)?;
        let d = Dimensional {
            mass_rotor,
            mass_ball,
            radius,
            length,
            ei,
            j,
            jz,
            eccentricity,
            drag,
            c_t,
            c_r,
            omega,
            n_balls: r.n_balls,
        };
        new(&d)?;
        Ok(d)
    }

    /// `p.with(param, value)` for a dimensional field or a ratio, as the dimensional set.
    pub fn with(p: &Params, param: Param, value: f64) -> R<Dimensional> {
        let mut d = p.dimensional();
        if let Access::Ratio { copy, .. } = param.spec().access {
            if p.get(param) == value {
                return Ok(d);
            }
            let mut r = p.ratios();
            r.set(param, value)?;
            let n = from_ratios(&r)?;
            copy(&mut d, &n);
        } else {
            d.set(param, value)?;
        }
        new(&d)?;
        Ok(d)
    }
}

// errors are compared by their Debug text (`AbbError`'s `==` fails on a NaN value)
fn bits(d: &Dimensional) -> [u64; 13] {
    [
        d.mass_rotor,
        d.mass_ball,
        d.radius,
        d.length,
        d.ei,
        d.j,
        d.jz,
        d.eccentricity,
        d.drag,
        d.c_t,
        d.c_r,
        d.omega,
        d.n_balls as f64,
    ]
    .map(f64::to_bits)
}

/// A dimensional field or a ratio (the parameters whose `with` goes through the validation).
fn field_or_ratio() -> impl Strategy<Value = Param> {
    (0usize..Param::ALL.len())
        .prop_map(|i| Param::ALL[i])
        .prop_filter("not a rotor-specific slot", |p| {
            !matches!(p.spec().access, abbsim::params::Access::Extension(_))
        })
}

/// A value for `p`: mostly valid (near the paper's), sometimes hostile.
fn value_for(p: Param) -> impl Strategy<Value = f64> {
    let v = Params::paper().get(p);
    prop_oneof![
        6 => (0.02f64..50.0).prop_map(move |k| if p == Param::NBalls { (k / 5.0).floor() } else { v * k }),
        1 => any_f64(),
        1 => (0usize..HOSTILE.len()).prop_map(|i| HOSTILE[i]),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 4000, ..ProptestConfig::default() })]

    /// The fast validation path of `Params::with` (and of `Params::new` and
    /// `Params::from_ratios` under it) returns the parameters of the one-check-after-another
    /// reference bit for bit, and the same error, over random valid map cells (two ratios set
    /// in turn, as a map row and column do) and random invalid values.
    #[test]
    fn with_fast_path_is_the_reference(
        (p1, v1) in field_or_ratio().prop_flat_map(|p| (Just(p), value_for(p))),
        (p2, v2) in field_or_ratio().prop_flat_map(|p| (Just(p), value_for(p))),
    ) {
        let base = Params::paper();
        let got = base.with(p1, v1);
        let want = reference::with(&base, p1, v1);
        match (&got, &want) {
            (Ok(q), Ok(d)) => prop_assert_eq!(bits(&q.dimensional()), bits(d)),
            (Err(a), Err(b)) => prop_assert_eq!(format!("{a:?}"), format!("{b:?}")),
            _ => prop_assert!(false, "{p1} = {v1:e}: got {got:?}, reference {want:?}"),
        }
        if let Ok(row) = got {
            let got = row.with(p2, v2);
            let want = reference::with(&row, p2, v2);
            match (&got, &want) {
                (Ok(q), Ok(d)) => prop_assert_eq!(bits(&q.dimensional()), bits(d)),
                (Err(a), Err(b)) => prop_assert_eq!(format!("{a:?}"), format!("{b:?}")),
                _ => prop_assert!(false, "{p2} = {v2:e}: got {got:?}, reference {want:?}"),
            }
        }
    }

    /// `Params::new` and `Params::from_ratios` on arbitrary (mostly invalid) inputs: the same
    /// verdict and the same first error as the reference.
    #[test]
    fn new_and_from_ratios_fast_paths_are_the_reference(
        vals in proptest::collection::vec(prop_oneof![3 => 1e-3f64..10.0, 1 => any_f64(),
            1 => (0usize..HOSTILE.len()).prop_map(|i| HOSTILE[i])], 12),
        n in 0usize..(MAX_BALLS + 3),
    ) {
        let d = Dimensional { mass_rotor: vals[0], mass_ball: vals[1], radius: vals[2],
            length: vals[3], ei: vals[4], j: vals[5], jz: vals[6], eccentricity: vals[7],
            drag: vals[8], c_t: vals[9], c_r: vals[10], omega: vals[11], n_balls: n };
        match (Params::new(d), reference::new(&d)) {
            (Ok(q), Ok(())) => prop_assert_eq!(bits(&q.dimensional()), bits(&d)),
            (Err(a), Err(b)) => prop_assert_eq!(format!("{a:?}"), format!("{b:?}")),
            (a, b) => prop_assert!(false, "new({d:?}): got {a:?}, reference {b:?}"),
        }
        let r = Ratios { omega_ratio: vals[0], mass_ratio: vals[1], eccentricity_ratio: vals[2],
            drag_ratio: vals[3], zeta_t: vals[4], zeta_r: vals[5], length_ratio: vals[6],
            inertia_ratio: vals[7], polar_inertia_ratio: vals[8], mass_rotor: vals[9],
            radius: vals[10], ei: vals[11], n_balls: n };
        match (Params::from_ratios(r), reference::from_ratios(&r)) {
            (Ok(q), Ok(d)) => prop_assert_eq!(bits(&q.dimensional()), bits(&d)),
            (Err(a), Err(b)) => prop_assert_eq!(format!("{a:?}"), format!("{b:?}")),
            (a, b) => prop_assert!(false, "from_ratios({r:?}): got {a:?}, reference {b:?}"),
        }
    }
}

/// A value of `omega_ratio` for a sweep: mostly a map's, sometimes hostile (huge, so that ω or
/// its products overflow; negative; NaN; ±0; the row's own value).
fn omega_value() -> impl Strategy<Value = f64> {
    prop_oneof![
        6 => 0.0f64..6.0,
        2 => (-10.0f64..310.0).prop_map(|e| 10f64.powf(e)),
        1 => any_f64(),
        1 => (0usize..HOSTILE.len()).prop_map(|i| HOSTILE[i]),
        1 => Just(-0.0),
        1 => Just(f64::NAN),
        1 => Just(-1.0),
        1 => Just(f64::NEG_INFINITY),
    ]
}

fn params_bits(p: &Params) -> (Vec<u64>, String) {
    let mut v = bits(&p.dimensional()).to_vec();
    v.extend(p.extension_slots().map(f64::to_bits));
    (v, p.rotor().name().to_string())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3000, ..ProptestConfig::default() })]

    /// `Params::sweep(OmegaRatio).at(v)` (the per-row precomputation of a map fill) is
    /// `with(OmegaRatio, v)` bit for bit, with the same error, on rows made by setting one field
    /// or ratio of the paper's parameters (any value) or from arbitrary valid dimensional sets
    /// (extreme magnitudes, where the products with ω overflow first), for the three rotors,
    /// at map values and hostile ones, the row's own value among them.
    #[test]
    fn omega_sweep_is_with(
        (p1, v1) in field_or_ratio().prop_flat_map(|p| (Just(p), value_for(p))),
        vals in proptest::collection::vec(prop_oneof![3 => 1e-3f64..10.0,
            1 => (-300.0f64..300.0).prop_map(|e| 10f64.powf(e)), 1 => Just(0.0)], 12),
        n in 0usize..8,
        from_dimensional in proptest::bool::ANY,
        rotor in 0usize..3,
        ws in proptest::collection::vec(omega_value(), 6),
    ) {
        let row = if from_dimensional {
            let d = Dimensional { mass_rotor: vals[0], mass_ball: vals[1], radius: vals[2],
                length: vals[3], ei: vals[4], j: vals[5], jz: vals[6], eccentricity: vals[7],
                drag: vals[8], c_t: vals[9], c_r: vals[10], omega: vals[11], n_balls: n };
            Params::new(d)
        } else {
            Params::paper().with(p1, v1)
        };
        let Ok(row) = row else { return Ok(()) };
        let rotors = [RotorKind::StodolaGreen, RotorKind::Jeffcott, RotorKind::RigidTwoPlane];
        let row = row.with_rotor(rotors[rotor]);
        let sweep = row.sweep(Param::OmegaRatio);
        let own = row.get(Param::OmegaRatio);
        for w in ws.iter().copied().chain([own, 0.0]) {
            let (got, want) = (sweep.at(w), row.with(Param::OmegaRatio, w));
            match (&got, &want) {
                (Ok(a), Ok(b)) => prop_assert_eq!(params_bits(a), params_bits(b)),
                (Err(a), Err(b)) => prop_assert_eq!(format!("{a:?}"), format!("{b:?}")),
                _ => prop_assert!(false, "{w:e} on {row:?}: got {got:?}, with {want:?}"),
            }
        }
        // another parameter goes through `with`
        let s = row.sweep(p1);
        match (s.at(v1), row.with(p1, v1)) {
            (Ok(a), Ok(b)) => prop_assert_eq!(params_bits(&a), params_bits(&b)),
            (Err(a), Err(b)) => prop_assert_eq!(format!("{a:?}"), format!("{b:?}")),
            (a, b) => prop_assert!(false, "{p1} = {v1:e}: got {a:?}, with {b:?}"),
        }
    }
}
