//! `Primitive::nearest` runs per particle per frame: once warm, it must not
//! allocate. A counting global allocator checks that.

use primtrack::bvh;
use primtrack::primitives::{LearnConfig, Segmentation, Take, learn_primitive};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn nearest_does_not_allocate() {
    let take = Take {
        activity: "wave".into(),
        source: "tests/data/wave.bvh".into(),
        bvh: bvh::parse(include_bytes!("data/wave.bvh"), "wave.bvh").unwrap(),
    };
    for dims in [1, 3, 5] {
        let config = LearnConfig {
            segmentation: Segmentation::Whole,
            dims: Some(dims),
            points_per_trajectory: 2000,
            ..Default::default()
        };
        let p = learn_primitive(&[&take], &config).unwrap();
        assert_eq!(p.dims(), dims);
        let queries: Vec<Vec<f64>> = (0..200)
            .map(|i| (0..dims).map(|j| ((i * 3 + j) as f64).sin()).collect())
            .collect();
        let mut sum = 0.0;
        for q in &queries[..5] {
            sum += p.nearest(q).1; // warm-up (thread-local scratch)
        }
        let before = ALLOCATIONS.load(Ordering::Relaxed);
        for q in &queries {
            sum += p.nearest(q).1;
        }
        let after = ALLOCATIONS.load(Ordering::Relaxed);
        assert!(sum.is_finite());
        assert_eq!(after - before, 0, "{dims} dims: nearest allocated");
    }
}
