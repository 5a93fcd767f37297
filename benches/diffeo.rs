//! Applying and composing discretised diffeomorphisms (with uncertainty)
//! over domain sizes. `cargo bench --bench diffeo`.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use diffeolab::diffeo::Diffeo;
use diffeolab::domain::Domain;
use std::hint::black_box;
use std::time::Duration;

fn ops(c: &mut Criterion) {
    let mut group = c.benchmark_group("diffeo");
    group
        .sample_size(20)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(1));
    for side in [32usize, 64, 100, 200] {
        let d = Domain::new_2d(side, true, side, false);
        let a = Diffeo::translation(d, 2, 1);
        let b = Diffeo::translation(d, -1, 3);
        let y = diffeolab::synthetic::random_image(d, 1);
        let g = vec![0.1f32; d.len()];
        group.bench_with_input(BenchmarkId::new("apply", side), &side, |bch, _| {
            bch.iter(|| black_box(a.apply(black_box(&y))))
        });
        group.bench_with_input(
            BenchmarkId::new("apply_uncertain", side),
            &side,
            |bch, _| bch.iter(|| black_box(a.apply_uncertain(black_box(&y), black_box(&g)))),
        );
        group.bench_with_input(BenchmarkId::new("then", side), &side, |bch, _| {
            bch.iter(|| black_box(a.then(black_box(&b))))
        });
        group.bench_with_input(BenchmarkId::new("inverse", side), &side, |bch, _| {
            bch.iter(|| black_box(a.inverse()))
        });
        group.bench_with_input(BenchmarkId::new("distance", side), &side, |bch, _| {
            bch.iter(|| black_box(a.distance(black_box(&b))))
        });
    }
    group.finish();
}

criterion_group!(benches, ops);
criterion_main!(benches);
