//! Tests of the ensemble kernel (abbsim-sweep::ensemble): cross-method against single
//! simulations, thread independence, failures as data, cancellation, the memory cap and the
//! start coordinates of a basin.
#![allow(missing_docs)]

use abbsim::Model;
use abbsim::integrate::{Method, SimOptions, simulate};
use abbsim::sweep::ensemble::{
    self, BasinSpec, EnsembleOptions, MAX_ENSEMBLE_BYTES, Outcome, StartCoord, bytes_per_member,
};
use abbsim::sweep::fill::FillOptions;
use abbsim::{AbbError, Param, Params, paper_initial_state};

fn p3() -> Params {
    Params::paper()
        .with(Param::OmegaRatio, 3.0)
        .expect("valid ratio")
}

fn options(t_end: f64, threads: usize) -> EnsembleOptions {
    let mut sim = SimOptions::new(t_end);
    sim.method = Method::Dop853;
    let mut o = EnsembleOptions::new(sim);
    o.samples = 51;
    o.fill = FillOptions::default().threads(Some(threads));
    o
}

fn spec(p: Params, n: usize) -> BasinSpec {
    let a: Vec<f64> = (0..n).map(|i| 6.0 * i as f64 / n as f64).collect();
    BasinSpec {
        params: p,
        base: paper_initial_state(&Model::new(&p)),
        x: (StartCoord::parse("phi_1", &p).expect("name"), a.clone()),
        y: (StartCoord::parse("phi_2", &p).expect("name"), a),
    }
}

/// Equal outcomes and every float equal bit for bit (NaN included).
fn same_bits(a: &ensemble::Ensemble, b: &ensemble::Ensemble) -> bool {
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    a.outcome == b.outcome
        && a.errors == b.errors
        && [
            (&a.final_q, &b.final_q),
            (&a.final_qdot, &b.final_qdot),
            (&a.peak_r, &b.peak_r),
            (&a.late_peak_r, &b.late_peak_r),
            (&a.settle_time, &b.settle_time),
            (&a.stored, &b.stored),
        ]
        .iter()
        .all(|(x, y)| bits(x) == bits(y))
}

#[test]
fn cross_method_members_equal_single_simulations() {
    let p = p3();
    let s = spec(p, 3);
    let o = options(0.2, 2);
    let e = ensemble::basin(&s, 0..s.len(), &o, &mut |_, _| false).expect("runs");
    assert_eq!(e.len(), 9);
    for i in 0..9 {
        let mut sim = o.sim.clone();
        sim.y0 = Some(s.start(i));
        let sol = simulate(&Model::new(&p), &sim).expect("runs");
        let last = sol.len() - 1;
        assert_eq!(
            &e.final_q[i * 6..(i + 1) * 6],
            &sol.q[last][..],
            "member {i}"
        );
        assert_eq!(&e.final_qdot[i * 6..(i + 1) * 6], &sol.qdot[last][..]);
    }
}

#[test]
fn cross_method_thread_count_and_chunking_do_not_change_bits() {
    let s = spec(p3(), 4);
    let one = ensemble::basin(&s, 0..s.len(), &options(0.1, 1), &mut |_, _| false).expect("runs");
    let mut o = options(0.1, 3);
    o.fill.chunk = 3;
    o.fill.adaptive = false;
    let three = ensemble::basin(&s, 0..s.len(), &o, &mut |_, _| false).expect("runs");
    assert!(same_bits(&one, &three));
    // a sub-range is the same members (a chunk of a distributed map)
    let part = ensemble::basin(&s, 5..11, &o, &mut |_, _| false).expect("runs");
    assert_eq!(part.final_q[..], one.final_q[5 * 6..11 * 6]);
}

#[test]
fn faults_a_failing_member_is_data_with_its_error() {
    let p = p3();
    let mut bad = paper_initial_state(&Model::new(&p));
    bad[10] = 1e200; // a ball rate whose centrifugal force overflows
    let starts = [paper_initial_state(&Model::new(&p)), bad].concat();
    let e = ensemble::run_list(&[p], Some(&starts), 2, &options(0.02, 2), &mut |_, _| false)
        .expect("runs");
    assert_ne!(e.outcome[0], Outcome::Failed);
    assert_eq!(e.outcome[1], Outcome::Failed);
    assert_eq!(e.errors.len(), 1);
    assert_eq!(e.errors[0].0, 1);
    assert!(
        e.errors[0].1.contains("no convergence"),
        "{}",
        e.errors[0].1
    );
    assert!(e.final_q[6..].iter().all(|v| v.is_nan()));
}

#[test]
fn cancellation_as_members_complete() {
    let s = spec(p3(), 3);
    let mut o = options(0.01, 1);
    o.fill.chunk = 2;
    o.fill.adaptive = false;
    let mut seen = Vec::new();
    let r = ensemble::basin(&s, 0..s.len(), &o, &mut |done, total| {
        assert_eq!(total, 9);
        seen.push(done);
        done >= 4
    });
    assert_eq!(r, Err(AbbError::Cancelled));
    // called as members are delivered (and on 50 ms ticks), never going back, last at 4
    assert!(seen.windows(2).all(|w| w[0] <= w[1]), "{seen:?}");
    assert_eq!(seen.last(), Some(&4), "{seen:?}");
}

#[test]
fn cancellation_stops_the_running_members() {
    // two members of 10^4 s each (hours of integration): a cancel after 0.2 s must stop them
    // within an integrator step, not after they finish
    let p = p3();
    let starts = [
        paper_initial_state(&Model::new(&p)),
        paper_initial_state(&Model::new(&p)),
    ]
    .concat();
    let o = options(1e4, 2);
    let t0 = std::time::Instant::now();
    let r = ensemble::run_list(&[p], Some(&starts), 2, &o, &mut |_, _| {
        t0.elapsed().as_secs_f64() > 0.2
    });
    assert_eq!(r.map(|e| e.len()), Err(AbbError::Cancelled));
    assert!(t0.elapsed().as_secs_f64() < 5.0, "{:?}", t0.elapsed());
}

#[test]
fn streamed_fill_is_ordered_for_uneven_items_and_any_threads() {
    use abbsim::sweep::fill::run_streamed;
    for threads in [1, 2, 3] {
        for chunk in [1, 2, 64] {
            let mut fill = FillOptions::default().threads(Some(threads));
            fill.chunk = chunk;
            let mut got = Vec::new();
            let mut last = 0;
            run_streamed(
                23,
                &fill,
                |i| {
                    // uneven costs: a slow item every third
                    std::thread::sleep(std::time::Duration::from_millis(if i % 3 == 0 {
                        6
                    } else {
                        1
                    }));
                    i * i
                },
                &mut |i, v| got.push((i, v)),
                &mut |done, total| {
                    assert!(done >= last && total == 23);
                    last = done;
                    false
                },
            )
            .expect("runs");
            assert_eq!(got, (0..23).map(|i| (i, i * i)).collect::<Vec<_>>());
            assert_eq!(last, 23);
        }
    }
    // no item: the hook once, nothing delivered
    let mut n = 0;
    run_streamed(
        0,
        &FillOptions::default(),
        |i| i,
        &mut |_, _: usize| n += 1,
        &mut |_, _| false,
    )
    .expect("runs");
    assert_eq!(n, 0);
}

#[test]
fn memory_cap_refuses_up_front_with_the_size() {
    let p = p3();
    let per = bytes_per_member(6, 0);
    assert_eq!(per, 8 * 15 + 1);
    // a million-start basin fits (summaries only) ...
    assert!(1_000_000 * per < MAX_ENSEMBLE_BYTES);
    ensemble::check_size(1_000_000, 6, 0).expect("fits");
    // ... ten million does not, and the message has the size
    let err = ensemble::check_size(10_000_000, 6, 0).expect_err("too large");
    assert!(err.to_string().contains("1.210 GB"), "{err}");
    let mut s = spec(p, 1);
    s.x.1 = vec![0.0; 4000];
    s.y.1 = vec![0.0; 4000];
    let e = ensemble::basin(&s, 0..s.len(), &options(1.0, 1), &mut |_, _| panic!("ran"));
    assert!(matches!(e, Err(AbbError::InvalidOption { .. })));
}

#[test]
fn analytic_polar_start_coordinates() {
    let p = p3();
    let d = p.ndof();
    let mut y = paper_initial_state(&Model::new(&p));
    StartCoord::parse("r0", &p)
        .expect("name")
        .apply(&mut y, d, 2e-3);
    StartCoord::parse("psi0", &p)
        .expect("name")
        .apply(&mut y, d, 0.5);
    StartCoord::parse("psi_dot", &p)
        .expect("name")
        .apply(&mut y, d, 3.0);
    let (s, c) = 0.5_f64.sin_cos();
    assert!((y[0] - 2e-3 * c).abs() < 1e-18 && (y[1] + 2e-3 * s).abs() < 1e-18);
    // ẋ = −r ψ̇ sin ψ, ẏ = −r ψ̇ cos ψ (ṙ = 0)
    assert!((y[d] + 2e-3 * 3.0 * s).abs() < 1e-17 && (y[d + 1] + 2e-3 * 3.0 * c).abs() < 1e-17);
    assert!(StartCoord::parse("phi_3", &p).is_err());
    assert_eq!(
        StartCoord::parse("phi_2_dot", &p).expect("name"),
        StartCoord::Qdot(5)
    );
}

/// Issue 25 item 5: the outcome classifier asks the model. The rigid two-plane rotor started
/// at its stable balanced state with a static imbalance at a phase β ≠ 0 (and a couple
/// imbalance) stays there and is "balanced" — the old classifier restated the paper's balance
/// condition |Σ m R e^{iφ} + M ε| (phase 0, one race) and called it "unbalanced" (final r
/// 5e-13 m). The misfit the classifier uses is zero at the balanced state and large with the
/// balls away from it.
#[test]
fn cross_method_classifier_asks_the_model_two_plane_with_imbalance_phase() {
    use abbsim::stability::analyze;
    for beta in [0.0, 0.7, 2.0, -1.3] {
        let p = Params::rodrigues_2011(0.01, 0.005, 0.004, beta, 0.05, 4.5).expect("valid");
        let model = Model::new(&p);
        assert_eq!(
            analyze(&model).expect("analyze").verdict,
            abbsim::Verdict::Stable,
            "β = {beta}"
        );
        let q = model.balanced_state().expect("exists");
        assert!(model.ball_misfit(&q).expect("misfit") <= 1e-12 * model.ball_capacity());
        let mut y0 = q.clone();
        y0.extend(vec![0.0; q.len()]);
        let mut sim = SimOptions::new(60.0);
        sim.method = Method::Dop853;
        let mut o = EnsembleOptions::new(sim);
        o.samples = 61;
        let e = ensemble::run_list(&[p], Some(&y0), 1, &o, &mut |_, _| false).expect("runs");
        assert_eq!(
            e.outcome[0],
            Outcome::Balanced,
            "β = {beta}: {:?}",
            e.errors
        );
        // all balls together at φ = 0 are far from the resultants the model needs (beyond the
        // classifier's threshold, 0.05 of the capacity)
        let mut together = q.clone();
        for v in &mut together[4..] {
            *v = 0.0;
        }
        let tol = o.criteria.imbalance_tol * model.ball_capacity();
        assert!(model.ball_misfit(&together).expect("misfit") > 10.0 * tol);
    }
}
