//! Parallel linear algebra changes only the summation order: the sparse path run on two
//! threads and sequentially gives the same modes to round-off (issue 6, item 5). Its own
//! test binary because faer's parallelism setting is process-wide.

use flexvd_fem::{Chassis, Method, PrepSettings, prepare};

#[test]
fn parallel_and_sequential_runs_agree() {
    let ch = Chassis::dune_buggy();
    let settings = PrepSettings {
        modes: 20,
        refine: 4,
        method: Method::Sparse,
        ..Default::default()
    };
    faer::set_global_parallelism(faer::Par::rayon(2));
    let par = prepare(&ch, &settings).unwrap();
    flexvd_fem::set_sequential();
    let seq = prepare(&ch, &settings).unwrap();
    for (a, b) in par.file.frequencies_hz.iter().zip(&seq.file.frequencies_hz) {
        // Both converge to backward errors ~1e-15; eigenvalues then agree to ~1e-12.
        assert!(
            (a / b - 1.0).abs() < 1e-10,
            "parallel {a} vs sequential {b}"
        );
    }
    // Same vectors (sign-normalized, well-separated modes 1-4): |b_par . M b_seq| = 1.
    let m = seq.m.to_dense();
    let o = par.eigen.vectors.transpose() * &m * &seq.eigen.vectors;
    for a in 0..4 {
        assert!(
            (o[(a, a)] - 1.0).abs() < 1e-8,
            "mode {a}: overlap {}",
            o[(a, a)]
        );
    }
}
