//! A global allocator that counts: live bytes and their peak, so the fuzzer
//! can tell how much one input made the program allocate. Install it in the
//! binary or test that fuzzes:
//!
//! ```ignore
//! #[global_allocator]
//! static ALLOC: forage_fuzz::alloc::Counting = forage_fuzz::alloc::Counting;
//! ```
//!
//! Beyond [`set_ceiling`] bytes live it refuses to allocate (the process
//! then aborts), after printing which input was running: a runaway input
//! must not take the machine's memory with it.

use std::alloc::{GlobalAlloc, Layout, System};
use std::io::Write;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

pub struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);
static CEILING: AtomicUsize = AtomicUsize::new(usize::MAX);
static INSTALLED: AtomicBool = AtomicBool::new(false);
/// What is running, for the message before an abort (a static string).
static RUNNING: std::sync::atomic::AtomicPtr<u8> = std::sync::atomic::AtomicPtr::new(std::ptr::null_mut());
static RUNNING_LEN: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if !self.reserve(layout.size()) {
            return std::ptr::null_mut();
        }
        // SAFETY: forwarded unchanged to the system allocator.
        let p = unsafe { System.alloc(layout) };
        if p.is_null() {
            LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        }
        p
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        if !self.reserve(layout.size()) {
            return std::ptr::null_mut();
        }
        // SAFETY: forwarded unchanged to the system allocator.
        let p = unsafe { System.alloc_zeroed(layout) };
        if p.is_null() {
            LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        }
        p
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from this allocator, i.e. from System.
        unsafe { System.dealloc(ptr, layout) };
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let old = layout.size();
        if new_size > old && !self.reserve(new_size - old) {
            return std::ptr::null_mut();
        }
        // SAFETY: forwarded unchanged to the system allocator.
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if p.is_null() {
            if new_size > old {
                LIVE.fetch_sub(new_size - old, Ordering::Relaxed);
            }
        } else if new_size < old {
            LIVE.fetch_sub(old - new_size, Ordering::Relaxed);
        }
        p
    }
}

impl Counting {
    fn reserve(&self, n: usize) -> bool {
        INSTALLED.store(true, Ordering::Relaxed);
        let live = LIVE.fetch_add(n, Ordering::Relaxed) + n;
        if live > CEILING.load(Ordering::Relaxed) {
            LIVE.fetch_sub(n, Ordering::Relaxed);
            // No allocation from here on: a fixed message and the input's name.
            let mut err = std::io::stderr();
            let _ = err.write_all(b"forage-fuzz: allocation beyond the memory ceiling while running ");
            let (p, len) = (
                RUNNING.load(Ordering::Relaxed),
                RUNNING_LEN.load(Ordering::Relaxed),
            );
            if !p.is_null() {
                // SAFETY: set from a &'static str by `set_running`.
                let _ = err.write_all(unsafe { std::slice::from_raw_parts(p, len) });
            }
            let _ = err.write_all(b"; the input is saved as current-input in the failures folder\n");
            return false;
        }
        PEAK.fetch_max(live, Ordering::Relaxed);
        true
    }
}

/// Whether the counting allocator is the global one (it has allocated).
pub fn installed() -> bool {
    INSTALLED.load(Ordering::Relaxed)
}

/// Bytes allocated and not yet freed.
pub fn live() -> usize {
    LIVE.load(Ordering::Relaxed)
}

/// Starts a new peak measurement at the current live bytes.
pub fn reset_peak() {
    PEAK.store(LIVE.load(Ordering::Relaxed), Ordering::Relaxed);
}

/// The most bytes live since [`reset_peak`].
pub fn peak() -> usize {
    PEAK.load(Ordering::Relaxed)
}

/// Refuse allocations that would take the live bytes beyond `bytes`.
pub fn set_ceiling(bytes: usize) {
    CEILING.store(bytes, Ordering::Relaxed);
}

/// Names what runs now, for the message if the ceiling is hit.
pub fn set_running(what: &'static str) {
    RUNNING_LEN.store(what.len(), Ordering::Relaxed);
    RUNNING.store(what.as_ptr() as *mut u8, Ordering::Relaxed);
}
