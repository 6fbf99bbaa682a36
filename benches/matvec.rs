//! The time-domain step's matrix–vector product at the default drive's size (38 × 38, the
//! stiffness of the reduced model as the matrix): nalgebra's `gemv` (`Generic`) against every
//! kernel of `feeddrive::linalg::matvec` this CPU runs. Run: `cargo bench --features bench --bench matvec`.

use criterion::{criterion_group, criterion_main, Criterion};
use feeddrive::linalg::matvec::{self, Kernel};
use feeddrive::model::samples;
use feeddrive::sim::{FeedDrive, SimOptions};
use nalgebra::DVector;
use std::hint::black_box;

fn kernels(c: &mut Criterion) {
    let d = FeedDrive::new(&samples::default_drive(), 0.2, &SimOptions::default()).unwrap();
    let a = d.system().k.clone();
    let n = a.nrows();
    let x = DVector::from_fn(n, |i, _| (i as f64 * 0.37).sin());
    let mut y = DVector::zeros(n);
    for k in Kernel::available() {
        c.bench_function(&format!("gemv {n}×{n} {k:?}"), |b| {
            b.iter(|| matvec::gemv_with(k, &mut y, 1.0, black_box(&a), black_box(&x), 0.5))
        });
    }
}

criterion_group!(benches, kernels);
criterion_main!(benches);
