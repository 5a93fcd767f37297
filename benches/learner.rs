//! Learner update throughput over domain sizes and windows.
//!
//! One iteration feeds a batch of 32 tuples with a known shift and flushes
//! it; throughput is in cell × window-cell pairs. Data is built outside the
//! timed closure from fixed seeds. `cargo bench --bench learner`.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use diffeolab::diffeo::Diffeo;
use diffeolab::domain::Domain;
use diffeolab::estimator::{DdsEstimator, SearchWindow};
use std::time::Duration;

fn update(c: &mut Criterion) {
    let mut group = c.benchmark_group("learner_update");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    for side in [32usize, 64, 100, 200] {
        for window in [7usize, 15, 31] {
            if window > side {
                continue;
            }
            let d = Domain::new_2d(side, true, side, false);
            let r = window / 2;
            let w = SearchWindow { rows: r, cols: r };
            let tuples = diffeolab::synthetic::pairs(&Diffeo::translation(d, 1, -1), 32, 5);
            let mut est = DdsEstimator::new(d, w, 1).expect("window fits");
            group.throughput(Throughput::Elements((32 * d.len() * w.cells()) as u64));
            group.bench_with_input(
                BenchmarkId::new(format!("{side}x{side}"), window),
                &window,
                |b, _| {
                    b.iter(|| {
                        for (y0, y1) in &tuples {
                            est.update(0, y0, y1);
                        }
                        est.flush();
                    })
                },
            );
        }
    }
    group.finish();
}

/// The exact 8-bit learner on the same sizes (one batch of 256 tuples per
/// iteration; throughput in cell × window-cell × tuple triples).
fn update_u8(c: &mut Criterion) {
    use diffeolab::estimator_u8::{BATCH, DdsEstimatorU8};
    let mut group = c.benchmark_group("learner_update_u8");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    for side in [32usize, 64, 100, 200] {
        for window in [7usize, 15, 31] {
            if window > side {
                continue;
            }
            let d = Domain::new_2d(side, true, side, false);
            let r = window / 2;
            let w = SearchWindow { rows: r, cols: r };
            let truth = Diffeo::translation(d, 1, -1);
            let tuples: Vec<(Vec<u8>, Vec<u8>)> = (0..16)
                .map(|k| {
                    let y0: Vec<u8> = diffeolab::synthetic::random_image(d, k)
                        .iter()
                        .map(|&v| (v * 255.0) as u8)
                        .collect();
                    let y1 = truth.map().iter().map(|&s| y0[s as usize]).collect();
                    (y0, y1)
                })
                .collect();
            let mut est = DdsEstimatorU8::new(d, w, 1).expect("window fits");
            group.throughput(Throughput::Elements((BATCH * d.len() * w.cells()) as u64));
            group.bench_with_input(
                BenchmarkId::new(format!("{side}x{side}"), window),
                &window,
                |b, _| {
                    b.iter(|| {
                        for k in 0..BATCH {
                            let (y0, y1) = &tuples[k % tuples.len()];
                            est.update(0, y0, y1);
                        }
                        est.flush();
                    })
                },
            );
        }
    }
    group.finish();
}

criterion_group!(benches, update, update_u8);
criterion_main!(benches);
