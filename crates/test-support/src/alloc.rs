//! A global allocator that counts the heap allocations made on the thread
//! that watches.
//!
//! A test binary has one global allocator and registers it itself:
//!
//! ```ignore
//! #[global_allocator]
//! static ALLOC: test_support::CountingAlloc = test_support::CountingAlloc;
//! ```
//!
//! then [`allocations_in`] counts what a closure allocates. Only the calling
//! thread is counted, so the test harness's other threads do not disturb
//! the count.
// `GlobalAlloc` is an unsafe trait: counting needs an `unsafe impl` (it only
// forwards to the system allocator).
#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

thread_local! {
    // Const-initialised and without destructors: reading them allocates
    // nothing and works while a thread exits.
    static WATCHING: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<usize> = const { Cell::new(0) };
}

/// The system allocator, counting the allocations (and reallocations, which
/// allocate anew) of a thread inside [`allocations_in`].
pub struct CountingAlloc;

fn note() {
    let _ = WATCHING.try_with(|w| {
        if w.get() {
            let _ = COUNT.try_with(|c| c.set(c.get() + 1));
        }
    });
}

unsafe impl GlobalAlloc for CountingAlloc {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

/// Runs `f` and returns the number of heap allocations it made on this
/// thread.
///
/// # Panics
/// When [`CountingAlloc`] is not the global allocator of the test binary:
/// nothing would be counted and every check of zero would pass.
pub fn allocations_in(f: impl FnOnce()) -> usize {
    COUNT.set(0);
    WATCHING.set(true);
    // One allocation that must be seen.
    drop(std::hint::black_box(Box::new(0u8)));
    let probe = COUNT.get();
    if probe != 1 {
        WATCHING.set(false);
        panic!(
            "allocations_in: CountingAlloc is not the global allocator; register it in the \
             test binary: `#[global_allocator] static ALLOC: test_support::CountingAlloc = \
             test_support::CountingAlloc;`"
        );
    }
    f();
    WATCHING.set(false);
    COUNT.get() - probe
}
