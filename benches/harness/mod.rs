//! How every bench body runs: criterion times it, or it is counted.
//!
//! Without `COOPARM_BENCH_COUNT` each [`Group::bench`] is a criterion
//! `bench_function` (wall time, `benches/budgets.toml`). With
//! `COOPARM_BENCH_COUNT=<group/function>:<warm-up calls>:<counted calls>`
//! the bench binary runs that one body, first the warm-up calls and then the
//! counted calls inside [`counted_calls`], prints one line to stderr and
//! exits; every other body is skipped. `scripts/insn_check.py` runs it under
//! `valgrind --tool=callgrind --toggle-collect=<counted_calls>`, so only the
//! counted calls are measured (instruction budgets,
//! `benches/instruction_budgets.toml`): the fixture, the warm-up and the
//! process around them are not.

use criterion::measurement::WallTime;
use criterion::{BenchmarkGroup, Criterion};
use std::hint::black_box;

/// The environment variable that selects one body to count.
const COUNT_VAR: &str = "COOPARM_BENCH_COUNT";

/// A criterion group whose bodies can also be run for counting.
pub struct Group<'a> {
    name: String,
    group: BenchmarkGroup<'a, WallTime>,
    count: Option<Count>,
}

/// The body selected by `COOPARM_BENCH_COUNT`.
struct Count {
    id: String,
    warmup: usize,
    calls: usize,
}

impl<'a> Group<'a> {
    /// A benchmark group called `name` (the first part of each bench id).
    pub fn new(c: &'a mut Criterion, name: &str) -> Self {
        Self {
            name: name.to_string(),
            group: c.benchmark_group(name),
            count: count_request(),
        }
    }

    /// Times `body` as bench `<group>/<function>`, or counts it when it is
    /// the selected one (and then exits the process).
    pub fn bench<O>(&mut self, function: &str, mut body: impl FnMut() -> O) {
        let Some(count) = &self.count else {
            self.group.bench_function(function, |b| b.iter(&mut body));
            return;
        };
        let id = format!("{}/{}", self.name, function);
        if count.id != id {
            return;
        }
        let mut call = || {
            black_box(body());
        };
        for _ in 0..count.warmup {
            call();
        }
        counted_calls(count.calls, &mut call);
        eprintln!(
            "{COUNT_VAR}: counted {id}, {} calls after {} warm-up calls",
            count.calls, count.warmup
        );
        std::process::exit(0);
    }

    /// Ends the group (criterion's summary of it).
    pub fn finish(self) {
        self.group.finish();
    }
}

/// The bench binary's `main`: runs the criterion groups (as
/// `criterion_main!` does) from a stack frame aligned to a page.
///
/// The main thread's stack starts below the environment and the arguments,
/// so its alignment changes with their length; glibc's memcpy and memset
/// take a few instructions more or less with the alignment of their
/// operands. From a page-aligned frame every stack address below it has
/// the same alignment in every run, and the count does not depend on the
/// environment or on where the checkout is.
pub fn main(groups: &[fn()]) {
    #[repr(align(4096))]
    struct Page(u8);
    let page = Page(0);
    black_box(&page.0);
    for group in groups {
        group();
    }
    Criterion::default().configure_from_args().final_summary();
}

/// The calls callgrind measures: the gate collects instructions only while
/// this function runs (`--toggle-collect`), so it must stay a function of
/// its own.
#[inline(never)]
pub fn counted_calls(calls: usize, call: &mut dyn FnMut()) {
    for _ in 0..calls {
        call();
    }
}

/// Reads `COOPARM_BENCH_COUNT`; a malformed value ends the process with a
/// message that says the expected form.
fn count_request() -> Option<Count> {
    let value = std::env::var(COUNT_VAR).ok()?;
    let parsed = value.rsplitn(3, ':').collect::<Vec<_>>();
    if let [calls, warmup, id] = parsed[..] {
        if let (Ok(warmup), Ok(calls)) = (warmup.parse(), calls.parse()) {
            if calls > 0 && id.contains('/') {
                return Some(Count {
                    id: id.to_string(),
                    warmup,
                    calls,
                });
            }
        }
    }
    eprintln!(
        "{COUNT_VAR}={value:?}: expected <group/function>:<warm-up calls>:<counted calls>, \
         e.g. sdre/care_warm:10:100 (counted calls at least 1)"
    );
    std::process::exit(2);
}
