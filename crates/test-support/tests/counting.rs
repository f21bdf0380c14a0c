//! The counting allocator counts: what a closure allocates on this thread,
//! and nothing of what it does not.

#[global_allocator]
static ALLOC: test_support::CountingAlloc = test_support::CountingAlloc;

#[test]
fn counts_the_allocations_of_the_closure() {
    let mut kept = Vec::new();
    let n = test_support::allocations_in(|| {
        kept.push(std::hint::black_box(Box::new(1u64)));
        kept.push(std::hint::black_box(Box::new(2u64)));
    });
    // Two boxes and the vector's first buffer, then its growth to hold two.
    assert!(n >= 3, "{n}");
    let mut sum = 0u64;
    let none = test_support::allocations_in(|| {
        for b in &kept {
            sum += **b;
        }
    });
    assert_eq!((none, sum), (0, 3));
}

#[test]
fn other_threads_are_not_counted() {
    // The first spawn may initialise the runtime's thread machinery.
    std::thread::scope(|s| {
        s.spawn(|| {});
    });
    let n = test_support::allocations_in(|| {
        std::thread::scope(|s| {
            s.spawn(|| std::hint::black_box(vec![0u8; 64]));
        });
    });
    // Spawning allocates on this thread; the worker's vector is not counted.
    let spawn_only = test_support::allocations_in(|| {
        std::thread::scope(|s| {
            s.spawn(|| {});
        });
    });
    assert_eq!(n, spawn_only);
}
