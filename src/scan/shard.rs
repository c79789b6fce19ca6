//! Deterministic shards: `K/N` takes the K-th of N contiguous blocks of a plan's scenarios, so
//! N independent jobs (a job array, GNU parallel over hosts) cover the plan with no
//! coordination.
//!
//! Blocks rather than every N-th scenario: a plan lists the scenarios of one curve next to each
//! other (the first axes vary slowest), so a block keeps them on one host, which solves the
//! curve once; the shards' sizes still differ by at most one scenario.

use std::str::FromStr;

use crate::error::{Error, Result};

/// Shard `index` (1-based) of `count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// Which shard, from 1.
    pub index: usize,
    /// How many shards.
    pub count: usize,
}

impl Shard {
    /// The whole plan.
    pub const WHOLE: Shard = Shard { index: 1, count: 1 };

    /// A shard, checked: `1 <= index <= count`.
    pub fn new(index: usize, count: usize) -> Result<Self> {
        if count == 0 || index == 0 || index > count {
            return Err(Error::invalid(
                "shard",
                format!("{index}/{count}"),
                "K/N with 1 <= K <= N, e.g. 3/8",
            ));
        }
        Ok(Shard { index, count })
    }

    /// The scenario indices of this shard of a plan of `total` scenarios.
    pub fn range(&self, total: usize) -> std::ops::Range<usize> {
        let start = |k: usize| k * total / self.count;
        start(self.index - 1)..start(self.index)
    }
}

impl FromStr for Shard {
    type Err = Error;

    /// `K/N`, e.g. `3/8`.
    fn from_str(text: &str) -> Result<Self> {
        let refuse = || {
            Error::invalid(
                "shard",
                format!("'{text}'"),
                "K/N with 1 <= K <= N, e.g. 3/8",
            )
        };
        let (k, n) = text.trim().split_once('/').ok_or_else(refuse)?;
        let parse = |t: &str| t.trim().parse::<usize>().map_err(|_| refuse());
        Shard::new(parse(k)?, parse(n)?)
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_cover_every_scenario_once_for_any_count() {
        for total in [0, 1, 5, 13, 200] {
            for count in 1..=7 {
                let mut seen = vec![0; total];
                for index in 1..=count {
                    let range = Shard::new(index, count).unwrap().range(total);
                    assert!(range.len() <= total / count + 1);
                    for k in range {
                        seen[k] += 1;
                    }
                }
                assert!(seen.iter().all(|&n| n == 1), "{total} in {count}");
            }
        }
    }

    proptest::proptest! {
        /// Any plan size and shard count: the shards are contiguous, in order, cover every
        /// scenario once, and differ in size by at most one.
        #[test]
        fn shards_tile_any_plan(total in 0usize..100_000, count in 1usize..200) {
            let ranges: Vec<_> = (1..=count)
                .map(|k| Shard::new(k, count).unwrap().range(total))
                .collect();
            proptest::prop_assert_eq!(ranges[0].start, 0);
            proptest::prop_assert_eq!(ranges[count - 1].end, total);
            for pair in ranges.windows(2) {
                proptest::prop_assert_eq!(pair[0].end, pair[1].start);
            }
            let sizes: Vec<usize> = ranges.iter().map(|r| r.len()).collect();
            let (low, high) = (sizes.iter().min().unwrap(), sizes.iter().max().unwrap());
            proptest::prop_assert!(high - low <= 1);
        }
    }

    #[test]
    fn shard_text_is_parsed_or_refused() {
        assert_eq!("3/8".parse::<Shard>().unwrap(), Shard::new(3, 8).unwrap());
        for bad in ["0/4", "5/4", "1/0", "3", "a/b", "-1/4", ""] {
            let e = bad.parse::<Shard>().unwrap_err().to_string();
            assert!(e.contains("K/N"), "{bad}: {e}");
        }
    }
}
