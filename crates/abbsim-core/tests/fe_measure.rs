#![allow(missing_docs, clippy::print_stdout, clippy::unwrap_used)]
use abbsim_core::model::rotors::fe_beam::FeBeam;
use abbsim_core::stability::{Problem, analyze};
use std::time::Instant;

#[test]
#[ignore]
fn measure_today() {
    for dof in [20usize, 100, 400] {
        let b = FeBeam::steel_with_dof(dof);
        let sys = b.system(2, 5e-3, 400.0).unwrap();
        let t = Instant::now();
        let model = sys.model().unwrap();
        let t_model = t.elapsed();
        let t = Instant::now();
        let p = Problem::new(&model);
        let t_prep = t.elapsed();
        println!(
            "dof {dof}: model {t_model:?} prepare {t_prep:?} omega0 {}",
            p.omega0()
        );
        let t = Instant::now();
        let r = p.analyze(model.omega());
        println!("  analyze {:?}", t.elapsed());
        match &r {
            Ok(r) => println!(
                "  verdict {:?} eigen {:?} rh {:?} abscissa {} n_ev {} cp0 {:?} cplast {:?}",
                r.verdict,
                r.eigen_verdict,
                r.routh_hurwitz,
                r.abscissa,
                r.eigenvalues.len(),
                r.char_poly.first(),
                r.char_poly.last()
            ),
            Err(e) => println!("  error {e}"),
        }
        let t = Instant::now();
        let f = p.verdict_fast(model.omega());
        println!("  verdict_fast {:?} {:?}", t.elapsed(), f);
        let t = Instant::now();
        let f = p.abscissa_and_verdict(model.omega());
        println!("  abscissa_and_verdict {:?} {:?}", t.elapsed(), f);
        let _ = analyze;
    }
}
