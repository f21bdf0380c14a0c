//! Which payloads the DLCC search of Fig. 8 tries, and in what order: the
//! search without its trials, so that every plant (cooparm's in
//! [`crate::search`], MuJoCo's in `cooparm.mujoco.dlcc`) walks the same grid.
//!
//! Raise the payload by `step` from `start` until a trial fails (or `max`
//! passes), then narrow the interval between the last pass and the first
//! failure down to `refinement`. A round proposes `width` payloads at once
//! (a k-section of the interval instead of a bisection) for trials run in
//! parallel; the verdicts past a round's first failure are discarded, so the
//! answer is the sequential algorithm's whatever the width. Payloads are
//! whole grams, so the grid does not drift.

use crate::error::Result;
use crate::search::SearchGrid;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Phase {
    /// Raising the payload; the next coarse payload (g).
    Scan {
        next: u64,
    },
    /// Narrowing `(pass, fail)` (g).
    Refine {
        pass: u64,
        fail: u64,
    },
    Done,
}

/// The state of one search: the next round's payloads, and what the reported
/// verdicts have settled.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PayloadSearch {
    step: u64,
    refinement: u64,
    max: u64,
    width: u64,
    phase: Phase,
    last_pass: Option<u64>,
    first_fail: Option<u64>,
}

fn grams(kg: f64) -> u64 {
    (kg * 1000.0).round() as u64
}

impl PayloadSearch {
    /// A search over `grid` proposing `width` (>= 1) payloads a round.
    pub fn new(grid: &SearchGrid, width: usize) -> Result<PayloadSearch> {
        grid.validate()?;
        if width == 0 {
            return Err(crate::error::invalid("search width", ">= 1", width));
        }
        Ok(PayloadSearch {
            step: grams(grid.step).max(1),
            refinement: grams(grid.refinement).max(1),
            max: grams(grid.max),
            width: width as u64,
            phase: Phase::Scan {
                next: grams(grid.start),
            },
            last_pass: None,
            first_fail: None,
        })
    }

    /// The payloads (g, ascending) to try next; empty when the search is
    /// over.
    pub fn round(&self) -> Vec<u64> {
        let mut round: Vec<u64> = match self.phase {
            Phase::Scan { next } => (0..self.width)
                .map(|k| next + k * self.step)
                .take_while(|g| *g < self.max + self.step)
                .map(|g| g.min(self.max))
                .collect(),
            Phase::Refine { pass, fail } => {
                let span = fail - pass;
                (1..=self.width)
                    .map(|k| pass + span * k / (self.width + 1))
                    .filter(|g| *g > pass && *g < fail)
                    .collect()
            }
            Phase::Done => Vec::new(),
        };
        round.dedup();
        round
    }

    /// Reports the verdicts (`true`: passed) of the payloads of the last
    /// [`PayloadSearch::round`], in its order. Returns how many of them count:
    /// those up to and including the first failure (the rest are discarded,
    /// as if never run).
    pub fn report(&mut self, round: &[u64], passed: &[bool]) -> usize {
        let mut used = 0;
        for (&g, &ok) in round.iter().zip(passed) {
            used += 1;
            if ok {
                self.last_pass = Some(g);
            } else {
                self.first_fail = Some(g);
                break;
            }
        }
        self.phase = match (self.phase, self.last_pass, self.first_fail) {
            (Phase::Done, ..) => Phase::Done,
            (Phase::Scan { .. }, _, None) => match round.last() {
                Some(&last) if last < self.max && used == round.len() => Phase::Scan {
                    next: last + self.step,
                },
                _ => Phase::Done,
            },
            (_, Some(pass), Some(fail)) => Phase::Refine { pass, fail },
            // A failure with nothing passed below it: nothing to narrow.
            _ => Phase::Done,
        };
        if let Phase::Refine { pass, fail } = self.phase {
            if fail - pass <= self.refinement || self.round().is_empty() {
                self.phase = Phase::Done;
            }
        }
        used
    }

    /// True when no trial is left to run.
    pub fn is_done(&self) -> bool {
        self.phase == Phase::Done
    }

    /// The largest payload that passed (g): the DLCC once the search is done.
    pub fn last_pass(&self) -> Option<u64> {
        self.last_pass
    }

    /// The smallest payload that failed (g); `None` if every payload up to
    /// `max` passed.
    pub fn first_fail(&self) -> Option<u64> {
        self.first_fail
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Runs the search against a capacity of `capacity` g (a trial passes
    /// up to it), returning the DLCC and the trials counted.
    fn run(grid: &SearchGrid, width: usize, capacity: u64) -> (Option<u64>, Vec<u64>) {
        let mut s = PayloadSearch::new(grid, width).expect("grid");
        let mut tried = Vec::new();
        while !s.is_done() {
            let round = s.round();
            let verdicts: Vec<bool> = round.iter().map(|g| *g <= capacity).collect();
            let used = s.report(&round, &verdicts);
            tried.extend_from_slice(&round[..used]);
        }
        (s.last_pass(), tried)
    }

    const GRID: SearchGrid = SearchGrid {
        start: 0.0,
        step: 0.1,
        refinement: 0.001,
        max: 2.0,
    };

    #[test]
    fn finds_the_capacity_to_the_gram_at_any_width() {
        for capacity in [0, 1, 99, 100, 101, 734, 992, 1999, 2000] {
            for width in [1, 2, 3, 8] {
                let (dlcc, tried) = run(&GRID, width, capacity);
                assert_eq!(dlcc, Some(capacity), "capacity {capacity} g, width {width}");
                // Every counted trial below the capacity passed, above failed:
                // the counted trials are those of a sequential search.
                assert!(tried.windows(2).all(|w| w[0] != w[1]));
            }
        }
    }

    #[test]
    fn sequential_search_is_raise_then_bisect() {
        // 0, 100, ..., 800 pass, 900 fails; then bisection of (800, 900).
        let (_, tried) = run(&GRID, 1, 850);
        assert_eq!(
            &tried[..10],
            &[0, 100, 200, 300, 400, 500, 600, 700, 800, 900]
        );
        assert_eq!(&tried[10..13], &[850, 875, 862]);
    }

    #[test]
    fn a_failing_start_and_a_passing_max() {
        let start = SearchGrid { start: 0.3, ..GRID };
        assert_eq!(run(&start, 2, 100), (None, vec![300]));
        let (dlcc, tried) = run(&GRID, 4, 5000);
        assert_eq!(dlcc, Some(2000));
        assert_eq!(*tried.last().expect("trials"), 2000);
    }

    #[test]
    fn bad_grids_and_widths_are_refused() {
        assert!(PayloadSearch::new(&GRID, 0).is_err());
        let bad = SearchGrid { step: -1.0, ..GRID };
        assert!(PayloadSearch::new(&bad, 1).is_err());
    }
}
