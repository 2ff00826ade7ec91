//! The counting allocator counts. In its own test binary (its own process)
//! because the counters are global: in tests/fuzz.rs the mutant runs on other
//! threads free memory and reset the peak between this test's reads, and the
//! check failed there now and then.

use forage_fuzz::alloc;
use std::hint::black_box;

#[global_allocator]
static ALLOC: alloc::Counting = alloc::Counting;

#[test]
fn the_allocator_counts() {
    assert!(alloc::installed());
    let before = alloc::live();
    alloc::reset_peak();
    // black_box: an allocation that is never read may be optimised away.
    let v = black_box(vec![0u8; 10 << 20]);
    assert!(
        alloc::live() >= before + (10 << 20),
        "live {} before {before}",
        alloc::live()
    );
    assert!(
        alloc::peak() >= before + (10 << 20),
        "peak {} before {before}",
        alloc::peak()
    );
    drop(v);
    assert!(
        alloc::live() < before + (10 << 20),
        "live {} after the drop",
        alloc::live()
    );
}
