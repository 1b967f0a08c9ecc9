//! Sharding the case-level work of a stage, and counting it.
//!
//! `repro run all --shard K/N` computes only shard K of N of the cases of every stage that has
//! case-level work (the stages that call [`super::Ctx::cases`]; in the study, `coupled`), writes
//! them into the cache and stops that stage there: no stage entry is written for it and nothing
//! downstream runs. Stages without case-level work run as usual (every shard computes, or finds
//! cached, the same `modes` and `profiles`). When every shard is done, a plain `repro run all`
//! finds every case cached and only assembles.
//!
//! The partition is by case key: the keys of all the stage's cases are sorted and the case of
//! rank r (from 0) belongs to shard `r mod N + 1`. So it is deterministic, independent of the
//! thread count and of the order cases are listed in, exactly balanced in count (shards differ by
//! at most one case) and, since the keys are hashes, mixed across bridges, speeds and classes (so
//! balanced in cost too, up to sampling). Every case belongs to exactly one shard: a case one shard
//! computes is never computed by another (two shards may share work only if run with different
//! designs, and then they share exactly the cases whose keys agree, which are identical results).

use std::fmt;
use std::str::FromStr;
use std::sync::atomic::AtomicUsize;

/// Shard `k` of `n` (1-based, `1 <= k <= n`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    k: usize,
    n: usize,
}

impl Shard {
    /// Shard `k` of `n`; `None` unless `1 <= k <= n`.
    pub fn new(k: usize, n: usize) -> Option<Self> {
        (n >= 1 && (1..=n).contains(&k)).then_some(Self { k, n })
    }
    pub fn k(&self) -> usize {
        self.k
    }
    pub fn n(&self) -> usize {
        self.n
    }

    /// Which of `keys` belong to this shard: by rank in sorted key order.
    pub fn select(&self, keys: &[String]) -> Vec<bool> {
        let mut order: Vec<usize> = (0..keys.len()).collect();
        order.sort_by(|&a, &b| keys[a].cmp(&keys[b]));
        let mut mine = vec![false; keys.len()];
        for (rank, &i) in order.iter().enumerate() {
            mine[i] = rank % self.n == self.k - 1;
        }
        mine
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.k, self.n)
    }
}

impl FromStr for Shard {
    type Err = String;
    /// `K/N`, e.g. `3/8`.
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || format!("`{s}` is not K/N with whole numbers N >= 1 and K in 1..=N (e.g. 3/8)");
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let k: usize = k.trim().parse().map_err(|_| bad())?;
        let n: usize = n.trim().parse().map_err(|_| bad())?;
        if n == 0 {
            return Err(format!("`{s}`: N = 0, the number of shards must be at least 1"));
        }
        Shard::new(k, n).ok_or_else(|| format!("`{s}`: K = {k} is not in 1..={n}"))
    }
}

/// Which cases a running stage works on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Scope {
    /// Every case; the stage completes (the ordinary run).
    #[default]
    All,
    /// Only this shard's cases are computed; the stage stops after them.
    Shard(Shard),
    /// Nothing is computed: the cases are counted (cached / needed) and the stage stops.
    Census,
}

/// Case counts of a stage that stopped after its case-level work (a shard or a census).
#[derive(Debug, Default)]
pub struct Tally {
    /// Cases in scope: the shard's, or all of them for a census.
    pub in_scope: AtomicUsize,
    /// Cases of the whole stage.
    pub total: AtomicUsize,
}

/// Cases of a stage as `status` shows them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CaseCount {
    pub cached: usize,
    pub needed: usize,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn keys(n: usize) -> Vec<String> {
        (0..n).map(|i| crate::key::content_hash(format!("case {i}").as_bytes())).collect()
    }

    #[test]
    fn shards_partition_the_cases_exactly_and_evenly() {
        for (cases, n) in [(0, 1), (1, 3), (10, 1), (101, 4), (9800, 7), (24, 4)] {
            let ks = keys(cases);
            let mut owner = vec![0usize; cases];
            let mut sizes = Vec::new();
            for k in 1..=n {
                let sel = Shard::new(k, n).unwrap().select(&ks);
                for (i, s) in sel.iter().enumerate() {
                    if *s {
                        owner[i] += 1;
                    }
                }
                sizes.push(sel.iter().filter(|s| **s).count());
            }
            assert!(owner.iter().all(|o| *o == 1), "{cases} cases, {n} shards: every case in exactly one shard");
            let (lo, hi) = (sizes.iter().min().unwrap(), sizes.iter().max().unwrap());
            assert!(hi - lo <= 1, "{cases} cases, {n} shards: sizes {sizes:?}");
        }
    }

    #[test]
    fn shard_membership_does_not_depend_on_order() {
        let ks = keys(500);
        let mut rev = ks.clone();
        rev.reverse();
        let s = Shard::new(2, 3).unwrap();
        let a: Vec<&String> = ks.iter().zip(s.select(&ks)).filter(|(_, m)| *m).map(|(k, _)| k).collect();
        let mut b: Vec<&String> = rev.iter().zip(s.select(&rev)).filter(|(_, m)| *m).map(|(k, _)| k).collect();
        b.reverse();
        assert_eq!(a, b);
    }

    #[test]
    fn shard_arguments_are_validated() {
        assert_eq!("3/8".parse::<Shard>().unwrap(), Shard::new(3, 8).unwrap());
        assert_eq!("1/1".parse::<Shard>().unwrap().to_string(), "1/1");
        for bad in ["0/4", "5/4", "1/0", "0/0", "4", "a/4", "1/b", "-1/4", "1/4/2", ""] {
            let e = bad.parse::<Shard>().unwrap_err();
            assert!(e.contains(bad) || bad.is_empty(), "{bad}: {e}");
        }
        assert!("5/4".parse::<Shard>().unwrap_err().contains("K = 5 is not in 1..=4"));
        assert!("1/0".parse::<Shard>().unwrap_err().contains("at least 1"));
    }
}
