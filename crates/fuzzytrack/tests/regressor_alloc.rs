//! A counting global allocator proves that the joint-torque regressor allocates nothing once
//! the model's workspace and the output matrix exist, for the closed form and for chains,
//! directly and through the `Robot` enum.

mod chain_common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use chain_common::robot;
use fuzzytrack::model::{InertialRegressor, Planar2, Robot};
use nalgebra::DMatrix;

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn count<R: InertialRegressor>(model: &R) -> usize {
    let n = model.dof();
    let mut data = model.make_data();
    let mut y = DMatrix::zeros(n, model.inertial_param_count());
    let q: Vec<f64> = (0..n).map(|i| 0.1 * i as f64 - 0.3).collect();
    let qd: Vec<f64> = (0..n).map(|i| 0.2 - 0.05 * i as f64).collect();
    let qdd: Vec<f64> = (0..n).map(|i| 0.3 * i as f64).collect();
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    for _ in 0..3 {
        model.regressor(&mut data, &q, &qd, &qdd, &mut y);
    }
    ALLOCATIONS.load(Ordering::SeqCst) - before
}

#[test]
fn the_regressor_does_not_allocate() {
    assert_eq!(count(&Planar2::paper()), 0, "planar2");
    assert_eq!(count(&Robot::from(Planar2::paper())), 0, "Robot(planar2)");
    for name in ["paper-2link", "puma560", "panda"] {
        assert_eq!(count(&robot(name)), 0, "{name}");
        assert_eq!(count(&Robot::from(robot(name))), 0, "Robot({name})");
    }
}
