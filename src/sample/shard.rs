//! `--shard k/K`: the k-th of K contiguous, equal ranges of sample indices (docs/design.md §12), numbered
//! k = 0 … K−1 as Slurm's `--array=0-…` (`SLURM_ARRAY_TASK_ID`) and Kubernetes Indexed Jobs
//! (`JOB_COMPLETION_INDEX`) number their tasks.

use super::SampleRange;

/// Shard `index` of `count`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Shard {
    /// `k`, from 0.
    pub index: u64,
    /// `K`, at least 1.
    pub count: u64,
}

/// Why a shard's text or range cannot be used; each names the text as given.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ShardError {
    /// Not two decimal numbers around a `/`.
    #[error("`{0}` is not of the form k/K (shard k of K, k = 0 … K−1), e.g. 0/4")]
    Malformed(String),
    #[error("`{0}`: the shard count K must be at least 1")]
    /// `K = 0`.
    NoShards(String),
    #[error("`{text}`: the shard index k must be below the shard count K = {count} (k = 0 … {})", count - 1)]
    /// `k ≥ K`.
    IndexTooLarge {
        /// The shard as written.
        text: String,
        /// `K`.
        count: u64,
    },
    #[error(
        "`{text}`: {count} shards of {samples} samples would leave shards empty; use at most {samples} shards"
    )]
    /// More shards than samples: some shard would be empty.
    TooMany {
        /// The shard as written.
        text: String,
        /// `K`.
        count: u64,
        /// The run's samples.
        samples: u64,
    },
}

impl Shard {
    /// The whole run as one shard.
    pub const WHOLE: Shard = Shard { index: 0, count: 1 };

    /// Parses `k/K`, checking `K ≥ 1` and `k < K`.
    pub fn parse(text: &str) -> Result<Self, ShardError> {
        let malformed = || ShardError::Malformed(text.to_string());
        let (k, n) = text.trim().split_once('/').ok_or_else(malformed)?;
        let parse = |s: &str| {
            let s = s.trim();
            if s.is_empty() || !s.bytes().all(|b| b.is_ascii_digit()) {
                return Err(malformed());
            }
            s.parse::<u64>().map_err(|_| malformed())
        };
        let (index, count) = (parse(k)?, parse(n)?);
        if count == 0 {
            return Err(ShardError::NoShards(text.to_string()));
        }
        if index >= count {
            return Err(ShardError::IndexTooLarge {
                text: text.to_string(),
                count,
            });
        }
        Ok(Shard { index, count })
    }

    /// This shard's indices of a run of `samples`: `[⌊k·N/K⌋, ⌊(k+1)·N/K⌋)`, so the K ranges are
    /// contiguous, cover `[0, N)` and differ in length by at most one. Refuses `K > N`.
    pub fn range(&self, samples: u64) -> Result<SampleRange, ShardError> {
        if self.count > samples {
            return Err(ShardError::TooMany {
                text: self.to_string(),
                count: self.count,
                samples,
            });
        }
        let at = |k: u64| (k as u128 * samples as u128 / self.count as u128) as u64;
        Ok(SampleRange::new(at(self.index), at(self.index + 1)))
    }

    /// Whether this is the whole run (`K = 1`).
    pub fn is_whole(&self) -> bool {
        self.count == 1
    }
}

impl Default for Shard {
    /// [`Shard::WHOLE`].
    fn default() -> Self {
        Shard::WHOLE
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
    fn shards_tile_the_indices_in_nearly_equal_ranges() {
        for (n, k) in [(10, 3), (1_000_000, 7), (5, 5), (u64::MAX, 3)] {
            let mut next = 0;
            for i in 0..k {
                let r = Shard { index: i, count: k }.range(n).unwrap();
                assert_eq!(r.start, next);
                assert!(r.len() == n / k || r.len() == n / k + 1);
                next = r.end;
            }
            assert_eq!(next, n);
        }
    }

    #[test]
    fn bad_shards_are_refused() {
        assert_eq!(Shard::parse(" 2/4 "), Ok(Shard { index: 2, count: 4 }));
        for bad in ["", "3", "a/4", "1/", "-1/4", "1/4/2", "+1/4"] {
            assert!(
                matches!(Shard::parse(bad), Err(ShardError::Malformed(_))),
                "{bad}"
            );
        }
        assert!(matches!(Shard::parse("0/0"), Err(ShardError::NoShards(_))));
        assert!(matches!(
            Shard::parse("4/4"),
            Err(ShardError::IndexTooLarge { count: 4, .. })
        ));
        assert!(Shard::parse("1/9").unwrap().range(5).is_err());
    }
}
