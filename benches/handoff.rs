//! What handing one parallel step of a frame to a second thread costs when that thread
//! has gone to sleep since its last job, as it has after the serial parts of a frame. Each
//! step is two jobs of 25 to 400 µs (the steps of lowering a 20 k to a 200 k triangle
//! mesh), run by `Threads(2)` from a thread outside any pool (the step wakes a worker, then
//! sleeps until the worker is done) and from inside `run_frame` (the step's jobs wait on
//! the deque of a thread that is awake, and the worker takes one only if it wakes in
//! time). Each step follows an untimed pause of 1 ms.

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use shadelab::backend::png::{Threads, run_frame};
use shadelab::workers::Workers;

/// `rounds` steps of a dependent multiply-rotate chain (about 1.2 ns each).
fn spin(rounds: u32) {
    let mut x = u64::from(rounds) | 1;
    for _ in 0..rounds {
        x = black_box(x.wrapping_mul(0x9e37_79b9_7f4a_7c15).rotate_left(17));
    }
    black_box(x);
}

/// `iterations` steps of two jobs of `rounds` each, each step after an untimed pause of
/// 1 ms, on `workers`.
fn steps(iterations: u64, rounds: u32, workers: &Threads) -> Duration {
    let mut total = Duration::ZERO;
    for _ in 0..iterations {
        std::thread::sleep(Duration::from_millis(1));
        let start = Instant::now();
        workers.run(2, &|_| spin(rounds));
        total += start.elapsed();
    }
    total
}

fn handoff(c: &mut Criterion) {
    let mut group = c.benchmark_group("handoff");
    group.sample_size(20);
    for (name, rounds) in [("25us", 20_000), ("100us", 80_000), ("400us", 320_000)] {
        group.bench_function(format!("{name}/one_thread"), |b| {
            b.iter_custom(|n| steps(n, rounds, &Threads(1)))
        });
        group.bench_function(format!("{name}/outside_a_pool"), |b| {
            b.iter_custom(|n| steps(n, rounds, &Threads(2)))
        });
        group.bench_function(format!("{name}/in_run_frame"), |b| {
            b.iter_custom(|n| run_frame(2, || steps(n, rounds, &Threads(2))))
        });
    }
    group.finish();
}

criterion_group!(benches, handoff);
criterion_main!(benches);
