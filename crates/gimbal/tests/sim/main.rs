//! Simulation: the open-loop plant, friction, and the closed loop with the paper's experiments.
//!
//! The binary counts allocations per thread (for the `no_alloc` tests): the test harness's own
//! threads allocate at times of their choosing, so only the calling thread's count is compared.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

mod closed_loop_checks;
mod closed_loop_no_alloc;
mod closed_loop_paper;
mod closed_loop_sampled;
mod friction;
mod no_alloc;
mod open_loop;

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

/// Allocations (and reallocations) made so far by the calling thread.
pub fn allocations() -> usize {
    ALLOCATIONS.with(|c| c.get())
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[path = "../common/scratch.rs"]
mod scratch;
pub use scratch::scratch;
