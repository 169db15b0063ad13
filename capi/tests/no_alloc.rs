//! `comply_map_query` allocates nothing: a counting global allocator sees no allocation, not
//! even a reallocation, on the querying thread across 10⁵ queries of each map — in regions,
//! outside them, and beyond every cell (the neighbourhood search).

mod common;

use comply_c::*;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

/// The system allocator, counting each thread's allocations.
struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|n| n.set(n.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.with(|n| n.set(n.get() + 1));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

fn allocations() -> u64 {
    ALLOCATIONS.with(Cell::get)
}

#[test]
fn queries_allocate_nothing() {
    for (name, samples) in [("block_tracking", 20_000), ("box_in_corner", 20_000)] {
        let (_dir, path, map) = common::built_map(name, samples);
        let c_path = common::c_path(&path);
        let mut err = [0 as std::ffi::c_char; 256];
        let cmap = unsafe { comply_map_open(c_path.as_ptr(), err.as_mut_ptr(), err.len()) };
        assert!(!cmap.is_null());
        let wrenches = common::wrenches(&map, 100_000);
        let mut hit = std::mem::MaybeUninit::<ComplyHit>::zeroed();
        let mut answered = 0u64;
        let before = allocations();
        for w in &wrenches {
            let status = unsafe { comply_map_query(cmap, w.as_ptr(), hit.as_mut_ptr()) };
            answered += u64::from(status == ComplyStatus::ComplyOk);
        }
        let during = allocations() - before;
        assert!(answered > 50_000, "{name}: {answered} answered");
        assert_eq!(during, 0, "{name}: {during} allocations in 10⁵ queries");
        // The counter counts: opening a map allocates.
        let before = allocations();
        let again = unsafe { comply_map_open(c_path.as_ptr(), err.as_mut_ptr(), err.len()) };
        assert!(allocations() > before);
        unsafe {
            comply_map_close(again);
            comply_map_close(cmap);
        }
    }
}
