//! fe-prep's stages on the paper's 306-DOF chassis and a 10680-DOF refinement
//! (`cargo bench -p flexvd-fem`). The larger scale study (to 1e5 DOF, with SciPy as anchor)
//! is scripts/bench.sh, which times the fe-prep binary.

use criterion::{Criterion, criterion_group, criterion_main};
use flexvd_fem::assembly::{assemble, rigid_modes};
use flexvd_fem::invariants::invariants;
use flexvd_fem::points::mass_points;
use flexvd_fem::{Chassis, Method, PrepSettings, prepare};
use nalgebra::Vector3;
use std::hint::black_box;

fn stages(c: &mut Criterion) {
    let ch = Chassis::dune_buggy();
    let mut g = c.benchmark_group("fe-prep 306 DOF");
    g.sample_size(20);
    g.bench_function("whole (dense, 4 modes)", |b| {
        b.iter(|| prepare(black_box(&ch), &PrepSettings::default()).unwrap())
    });
    g.bench_function("whole (sparse, 4 modes)", |b| {
        b.iter(|| {
            prepare(
                black_box(&ch),
                &PrepSettings {
                    method: Method::Sparse,
                    ..Default::default()
                },
            )
            .unwrap()
        })
    });
    g.bench_function("assembly", |b| b.iter(|| assemble(black_box(&ch.mesh))));
    let p = prepare(&ch, &PrepSettings::default()).unwrap();
    let origin = Vector3::from(p.file.body_origin);
    g.bench_function("invariants (4 modes)", |b| {
        b.iter(|| invariants(&mass_points(&ch.mesh, origin), black_box(&p.eigen.vectors)))
    });
    g.finish();

    let fine = ch.refined(20);
    let mut g = c.benchmark_group("fe-prep 10680 DOF");
    g.sample_size(10);
    for modes in [4, 20] {
        g.bench_function(format!("whole (sparse, {modes} modes)"), |b| {
            b.iter(|| {
                prepare(
                    black_box(&fine),
                    &PrepSettings {
                        modes,
                        method: Method::Sparse,
                        ..Default::default()
                    },
                )
                .unwrap()
            })
        });
    }
    let (k, m) = assemble(&fine.mesh);
    let rigid = rigid_modes(&fine.mesh, origin);
    g.bench_function("eigen only (sparse, 20 modes)", |b| {
        b.iter(|| flexvd_fem::eigen::sparse(&k, &m, &rigid, 20, Default::default()).unwrap())
    });
    g.finish();
}

criterion_group!(benches, stages);
criterion_main!(benches);
