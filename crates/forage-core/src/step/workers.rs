//! A persistent team of worker threads for one `advance`: the threads are
//! started once, and each parallel phase of each step is handed to them
//! through a phase barrier instead of a fork and join per step. Waiting
//! threads spin briefly and then park: pure spinning loses badly on a
//! loaded two-core machine, parking at once costs a wake-up per phase.
//!
//! A phase is a job `f(t)` for every thread `t` in `0..threads`; the thread
//! that calls [`Workers::run`] does `t = 0` itself. Which data thread `t`
//! touches is the job's business (see [`Shards`]); results never depend on
//! which thread ran first, so any thread count gives the same mission.

use std::cell::UnsafeCell;
use std::panic::{self, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::thread::{self, Thread};

/// Spins of the wait loop before a waiting thread parks: 40-70 us on the
/// project's machine, about the sequential phases between two jobs at
/// 10^4 robots (apply, contested moves, end check, the grid's prefix pass).
const SPINS: u32 = 1 << 12;

type Job<'j> = &'j (dyn Fn(usize) + Sync);

struct Shared {
    /// Workers started (the team is them and the lead).
    workers: AtomicUsize,
    /// Bumped by the lead to start a phase (or to stop).
    generation: AtomicU64,
    /// Workers that finished the current phase.
    done: AtomicUsize,
    stop: AtomicBool,
    /// A worker's share of the current job panicked.
    panicked: AtomicBool,
    /// The current phase's job, valid while the lead waits in `run`.
    job: UnsafeCell<Option<Job<'static>>>,
    lead: Thread,
}

// SAFETY: `job` is written only by the lead while every worker waits for
// the next generation, and read by workers only after they saw it (the
// generation's Release/Acquire orders the write before the reads).
unsafe impl Sync for Shared {}

/// The team of worker threads; see the module doc.
pub(crate) struct Workers<'scope> {
    shared: &'scope Shared,
    workers: Vec<Thread>,
}

impl Workers<'_> {
    /// Starts `threads - 1` workers in `scope` (the caller is thread 0)
    /// and calls `body` with the team; stops them when `body` returns.
    pub fn with<R>(threads: usize, body: impl FnOnce(&Workers) -> R) -> R {
        let shared = Shared {
            workers: AtomicUsize::new(0),
            generation: AtomicU64::new(0),
            done: AtomicUsize::new(0),
            stop: AtomicBool::new(false),
            panicked: AtomicBool::new(false),
            job: UnsafeCell::new(None),
            lead: thread::current(),
        };
        thread::scope(|s| {
            // A worker the system refuses to start is simply not there:
            // fewer threads, same results.
            let mut workers = Vec::new();
            for t in 1..threads.max(1) {
                let shared = &shared;
                match thread::Builder::new().spawn_scoped(s, move || work(shared, t)) {
                    Ok(h) => workers.push(h.thread().clone()),
                    Err(_) => break,
                }
            }
            shared.workers.store(workers.len(), Ordering::SeqCst);
            let team = Workers {
                shared: &shared,
                workers,
            };
            // Dropping the team stops the workers, also when `body` panics
            // (the scope then joins them instead of waiting forever).
            body(&team)
        })
    }

    pub fn threads(&self) -> usize {
        self.workers.len() + 1
    }

    /// Runs `job(t)` for every thread `t`, this thread doing `t = 0`, and
    /// returns when all have finished.
    pub fn run(&self, job: &(dyn Fn(usize) + Sync)) {
        let s = self.shared;
        if self.workers.is_empty() {
            return job(0);
        }
        // SAFETY: the workers are all waiting for the next generation (the
        // last `run` waited for every one of them), so none reads `job`
        // now; the borrow is erased only until this call returns, after
        // every worker is done with it.
        unsafe {
            *s.job.get() = Some(std::mem::transmute::<Job<'_>, Job<'static>>(job));
        }
        s.done.store(0, Ordering::Relaxed);
        s.generation.fetch_add(1, Ordering::SeqCst);
        self.workers.iter().for_each(Thread::unpark);
        // Even if this thread's share panics, the workers must be done with
        // `job` before the panic leaves this call.
        let lead = panic::catch_unwind(AssertUnwindSafe(|| job(0)));
        wait_until(|| s.done.load(Ordering::Acquire) == self.workers.len());
        // SAFETY: as above; every worker has finished the job.
        unsafe { *s.job.get() = None };
        if let Err(p) = lead {
            panic::resume_unwind(p);
        }
        if s.panicked.swap(false, Ordering::SeqCst) {
            panic!("a worker thread of the step panicked (its message is above)");
        }
    }
}

impl Drop for Workers<'_> {
    fn drop(&mut self) {
        let s = self.shared;
        s.stop.store(true, Ordering::SeqCst);
        s.generation.fetch_add(1, Ordering::SeqCst);
        self.workers.iter().for_each(Thread::unpark);
    }
}

/// A worker's life: wait for a generation, run its share, report done.
fn work(s: &Shared, t: usize) {
    let mut seen = 0;
    loop {
        wait_until(|| s.generation.load(Ordering::Acquire) != seen);
        seen = s.generation.load(Ordering::Acquire);
        if s.stop.load(Ordering::SeqCst) {
            return;
        }
        // SAFETY: the lead wrote the job before bumping the generation we saw.
        if let Some(job) = unsafe { *s.job.get() } {
            // A panic is reported to the lead, which re-raises it; the
            // worker stays to finish the team's protocol.
            if panic::catch_unwind(AssertUnwindSafe(|| job(t))).is_err() {
                s.panicked.store(true, Ordering::SeqCst);
            }
        }
        if s.done.fetch_add(1, Ordering::AcqRel) + 1 == s.workers.load(Ordering::Relaxed) {
            s.lead.unpark();
        }
    }
}

/// Spins a little, then parks until `ready` (an unpark wakes it to re-check).
fn wait_until(ready: impl Fn() -> bool) {
    for _ in 0..SPINS {
        if ready() {
            return;
        }
        std::hint::spin_loop();
    }
    while !ready() {
        thread::park();
    }
}

/// A slice handed out as disjoint chunks of `size`, one per thread, to a
/// team job (which takes `&self` on every thread at once).
pub(crate) struct Shards<T> {
    ptr: *mut T,
    len: usize,
    size: usize,
}

// SAFETY: chunks are disjoint, and each is taken by one thread per job
// (the contract of `chunk`).
unsafe impl<T: Send> Sync for Shards<T> {}

impl<T> Shards<T> {
    pub fn new(slice: &mut [T], size: usize) -> Shards<T> {
        Shards {
            ptr: slice.as_mut_ptr(),
            len: slice.len(),
            size: size.max(1),
        }
    }

    /// Chunk `t` (empty past the end).
    ///
    /// # Safety
    /// Within one job, each `t` is taken by one thread only, and the slice
    /// given to `new` is not otherwise used until the job is over.
    #[allow(clippy::mut_from_ref)]
    pub unsafe fn chunk(&self, t: usize) -> &mut [T] {
        let start = (t * self.size).min(self.len);
        let end = (start + self.size).min(self.len);
        // SAFETY: in bounds; disjoint by the contract above.
        unsafe { std::slice::from_raw_parts_mut(self.ptr.add(start), end - start) }
    }
}

/// A slice that several threads of one team job write at slots they own
/// (e.g. a parallel counting sort: each thread writes the slots its own
/// counts reserved).
pub(crate) struct Scatter<T> {
    ptr: *mut T,
    len: usize,
}

// SAFETY: every slot is written by one thread only (the contract of `write`).
unsafe impl<T: Send> Sync for Scatter<T> {}

impl<T> Scatter<T> {
    pub fn new(slice: &mut [T]) -> Scatter<T> {
        Scatter {
            ptr: slice.as_mut_ptr(),
            len: slice.len(),
        }
    }

    /// Writes `value` at `slot`.
    ///
    /// # Safety
    /// Within one job no other thread writes or reads `slot`, and the slice
    /// given to `new` is not otherwise used until the job is over.
    pub unsafe fn write(&self, slot: usize, value: T) {
        assert!(slot < self.len, "slot {slot} outside 0..{}", self.len);
        // SAFETY: in bounds (checked); owned by this thread by the contract.
        unsafe { self.ptr.add(slot).write(value) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_thread_runs_its_share_of_every_phase() {
        for threads in 1..=3 {
            let mut data = vec![0u64; 1000];
            Workers::with(threads, |workers| {
                let size = data.len().div_ceil(workers.threads());
                for phase in 1..=200u64 {
                    let shards = Shards::new(&mut data, size);
                    // SAFETY: each t once per job.
                    workers.run(&|t| unsafe { shards.chunk(t) }.iter_mut().for_each(|x| *x += phase));
                }
            });
            assert!(data.iter().all(|&x| x == 200 * 201 / 2), "{threads} threads");
        }
    }

    /// A panic in any thread's share reaches the caller (and the team
    /// stops) instead of leaving the others waiting forever.
    #[test]
    fn a_panicking_share_is_raised_in_the_caller() {
        for bad in 0..3 {
            let caught = panic::catch_unwind(|| {
                Workers::with(3, |team| {
                    team.run(&|t| assert!(t != bad, "share {t} fails"));
                })
            });
            assert!(caught.is_err(), "share {bad}");
        }
        // And a panic outside any job still stops the workers.
        let caught = panic::catch_unwind(|| Workers::with(2, |_| panic!("body fails")));
        assert!(caught.is_err());
    }
}
