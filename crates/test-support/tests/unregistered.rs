//! Without the counting allocator registered, `allocations_in` refuses to
//! count (a zero would pass every no-allocation check).

#[test]
#[should_panic(expected = "CountingAlloc is not the global allocator")]
fn refuses_when_the_allocator_is_not_registered() {
    let _ = test_support::allocations_in(|| {});
}
