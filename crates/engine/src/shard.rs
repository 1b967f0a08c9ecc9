//! Sharding the case-level work of a stage, and counting it.
//!
//! `repro run all --shard K/N` computes only shard K of N of the cases of every stage that has
//! case-level work (the stages that call [`super::Ctx::cases`]; in the study, `coupled`), writes
//! them into the cache and stops that stage there: no stage entry is written for it and nothing
//! downstream runs. Stages without case-level work run as usual (every shard computes, or finds
//! cached, the same `modes` and `profiles`). When every shard is done, a plain `repro run all`
//! finds every case cached and only assembles.
//!
//! The partition is by case key, and by batch where a stage computes its cases in batches
//! ([`Shard::select_batches`]: whole batches to shards, balanced within one batch): alone, the
//! keys of all the stage's cases are sorted and the case of rank r (from 0) belongs to shard
//! `r mod N + 1`. So it is deterministic, independent of the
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

    /// Which of `keys` belong to this shard, each case alone: by rank in sorted key order (the
    /// case of rank r to shard `r mod N + 1`).
    pub fn select(&self, keys: &[String]) -> Vec<bool> {
        let alone: Vec<u64> = (0..keys.len() as u64).collect();
        self.select_batches(keys, &alone, 1)
    }

    /// Which of `keys` belong to this shard when the cases of one `batch[i]` are computed
    /// together, at most `max` at a time: whole batches go to shards. A group's cases are taken
    /// in key order and cut into batches of `max`; the batches, largest first and then by their
    /// first key, go each to the shard with the fewest cases so far (the lowest-numbered of
    /// equals). So the partition depends on the keys and the groups alone (not on the order of
    /// the cases, nor the thread count), every batch stays whole, and the shards' case counts
    /// differ by at most one batch. With every case its own batch it is [`Shard::select`]'s.
    pub fn select_batches(&self, keys: &[String], batch: &[u64], max: usize) -> Vec<bool> {
        assert_eq!(keys.len(), batch.len(), "one batch id per case");
        let mut groups: std::collections::BTreeMap<u64, Vec<usize>> = std::collections::BTreeMap::new();
        for (i, &b) in batch.iter().enumerate() {
            groups.entry(b).or_default().push(i);
        }
        let mut chunks: Vec<Vec<usize>> = Vec::new();
        for g in groups.values_mut() {
            g.sort_by(|&a, &b| keys[a].cmp(&keys[b]));
            chunks.extend(g.chunks(max.max(1)).map(<[usize]>::to_vec));
        }
        chunks.sort_by(|a, b| b.len().cmp(&a.len()).then_with(|| keys[a[0]].cmp(&keys[b[0]])));
        let (mut load, mut mine) = (vec![0usize; self.n], vec![false; keys.len()]);
        for c in &chunks {
            let to = (0..self.n).min_by_key(|&s| (load[s], s)).expect("n >= 1");
            load[to] += c.len();
            if to == self.k - 1 {
                c.iter().for_each(|&i| mine[i] = true);
            }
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
    use std::collections::BTreeSet;

    fn keys(n: usize) -> Vec<String> {
        (0..n).map(|i| crate::key::content_hash(format!("case {i}").as_bytes())).collect()
    }

    #[test]
    fn shards_keep_every_batch_whole_and_balance_within_one_batch() {
        // 7 groups of 37..340 cases, cut into batches of at most 100.
        let mut keys = Vec::new();
        let mut batch = Vec::new();
        for (g, n) in [37usize, 100, 140, 210, 340, 55, 99].iter().enumerate() {
            for i in 0..*n {
                keys.push(format!("{:016x}", (g as u64 * 1_000_003 + i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)));
                batch.push(g as u64);
            }
        }
        for n in [1usize, 2, 3, 4] {
            let sel: Vec<Vec<bool>> = (1..=n).map(|k| Shard::new(k, n).unwrap().select_batches(&keys, &batch, 100)).collect();
            // Every case in exactly one shard.
            for i in 0..keys.len() {
                assert_eq!(sel.iter().filter(|s| s[i]).count(), 1, "n = {n}, case {i}");
            }
            // Every batch (a group's cases in key order, cut by 100) whole in one shard.
            for g in 0..7u64 {
                let mut members: Vec<usize> = (0..keys.len()).filter(|&i| batch[i] == g).collect();
                members.sort_by(|&a, &b| keys[a].cmp(&keys[b]));
                for chunk in members.chunks(100) {
                    let owners: Vec<usize> = (0..n).filter(|&s| sel[s][chunk[0]]).collect();
                    assert!(chunk.iter().all(|&i| sel[owners[0]][i]), "n = {n}: a batch of group {g} split");
                }
            }
            // Balanced within one batch.
            let counts: Vec<usize> = sel.iter().map(|s| s.iter().filter(|m| **m).count()).collect();
            let (lo, hi) = (counts.iter().min().unwrap(), counts.iter().max().unwrap());
            assert!(hi - lo <= 100, "n = {n}: {counts:?}");
            // Not the order of the cases: reversed, the same cases per shard.
            let rk: Vec<String> = keys.iter().rev().cloned().collect();
            let rb: Vec<u64> = batch.iter().rev().copied().collect();
            for k in 1..=n {
                let r = Shard::new(k, n).unwrap().select_batches(&rk, &rb, 100);
                let a: BTreeSet<&String> = keys.iter().zip(&sel[k - 1]).filter(|x| *x.1).map(|x| x.0).collect();
                let b: BTreeSet<&String> = rk.iter().zip(&r).filter(|x| *x.1).map(|x| x.0).collect();
                assert_eq!(a, b);
            }
        }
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
