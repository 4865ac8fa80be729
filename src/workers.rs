//! Independent jobs, run where the caller decides: how lowering splits the work of a
//! large mesh.
//!
//! The core never starts a thread. It hands its jobs to a [`Workers`] the caller chooses:
//! [`OneThread`] in the browser and wherever one thread is wanted, a thread pool in the
//! PNG backend ([`crate::backend::png::Threads`]). Jobs write only their own part of the
//! result, so what is computed does not depend on how they are run.

use std::sync::{Mutex, MutexGuard, PoisonError};

/// Runs jobs `0..count`, in any order and maybe several at once.
pub trait Workers: Sync {
    /// How many jobs can run at once: splitting work into more gains nothing.
    fn threads(&self) -> usize;

    /// Runs `job(k)` for every `k` in `0..count` and returns when all are done.
    fn run(&self, count: usize, job: &(dyn Fn(usize) + Sync));
}

/// Every job on the calling thread, one after the other.
#[derive(Clone, Copy, Debug, Default)]
pub struct OneThread;

impl Workers for OneThread {
    fn threads(&self) -> usize {
        1
    }

    fn run(&self, count: usize, job: &(dyn Fn(usize) + Sync)) {
        (0..count).for_each(job);
    }
}

/// `.0` threads' worth of jobs, run on the calling thread last first: for tests that what
/// is computed does not depend on how the work is split or in which order its jobs run.
#[cfg(test)]
pub(crate) struct Backwards(pub usize);

#[cfg(test)]
impl Workers for Backwards {
    fn threads(&self) -> usize {
        self.0
    }

    fn run(&self, count: usize, job: &(dyn Fn(usize) + Sync)) {
        (0..count).rev().for_each(job);
    }
}

/// Locks `mutex`, poisoned or not: a job that panics makes the whole run panic where its
/// jobs are joined, so what a poisoned lock guards is never read as a result.
pub(crate) fn lock<T>(mutex: &Mutex<T>) -> MutexGuard<'_, T> {
    mutex.lock().unwrap_or_else(PoisonError::into_inner)
}

/// `job(k)` for every `k` in `0..count`, run by `workers`; the results in the order of
/// `k`, however the jobs ran.
pub(crate) fn map<T: Send>(
    workers: &dyn Workers,
    count: usize,
    job: impl Fn(usize) -> T + Sync,
) -> Vec<T> {
    let results: Vec<Mutex<Option<T>>> = (0..count).map(|_| Mutex::new(None)).collect();
    workers.run(count, &|k| {
        let result = job(k);
        *lock(&results[k]) = Some(result);
    });
    (results.into_iter())
        .map(|r| r.into_inner().unwrap_or_else(PoisonError::into_inner))
        .map(|r| r.expect("every job has run"))
        .collect()
}

/// Whether pieces of work of these `sizes` are best run one job each on `workers` (a
/// sheet's panels): there are several threads and several pieces, and none holds more
/// than half of the work. Else the largest is better split itself.
pub(crate) fn one_job_each(workers: &dyn Workers, sizes: impl Iterator<Item = usize>) -> bool {
    let (count, total, largest) = sizes.fold((0, 0, 0), |(n, total, largest), size| {
        (n + 1, total + size, largest.max(size))
    });
    workers.threads() > 1 && count > 1 && 2 * largest <= total
}

/// How many jobs `items` pieces of work are worth on `workers`: one per `per_job` pieces,
/// at least one and at most one per thread.
pub(crate) fn job_count(workers: &dyn Workers, items: usize, per_job: usize) -> usize {
    (items / per_job.max(1)).clamp(1, workers.threads().max(1))
}
