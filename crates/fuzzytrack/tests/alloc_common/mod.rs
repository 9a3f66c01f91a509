//! A counting global allocator, per thread (the tests of a file run in parallel), for the
//! tests that check a loop allocates nothing after set-up: `mod alloc_common;` installs it, and
//! [`allocations`] before and after the loop gives the allocations in between.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

/// The allocations (and reallocations) of this thread so far.
pub fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

fn count() {
    ALLOCATIONS.with(|c| c.set(c.get() + 1));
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

/// The counter sees an allocation, so that "no allocations" in a test means none happened,
/// not that the allocator is not installed or does not count.
#[test]
fn the_counting_allocator_counts() {
    let before = allocations();
    let boxed = std::hint::black_box(Box::new(1.0_f64));
    let mut grown = Vec::<u8>::with_capacity(1);
    grown.extend_from_slice(&[1, 2, 3, 4, 5, 6, 7, 8, 9]);
    assert_eq!(
        allocations() - before,
        3,
        "the box, the vector, and the vector grown once"
    );
    drop((boxed, grown));
}
