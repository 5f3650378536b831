//! Spreading a suite over a CI job matrix: `--partition hash:K/N` runs the cases whose name
//! hashes to bucket K of N (FNV-1a of the name, so a case stays in its bucket when others are
//! added or removed), `slice:K/N` the K-th of N contiguous slices of the suite in its order.
//! Every case is in exactly one partition of N; `shiftbench merge` joins the partial reports.

use crate::case::model::Case;

/// Which part of the suite a job runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Partition {
    Hash { k: usize, n: usize },
    Slice { k: usize, n: usize },
}

impl Partition {
    /// Parses `hash:K/N` or `slice:K/N` (1 <= K <= N).
    pub fn parse(spec: &str) -> Result<Partition, String> {
        let bad = || format!("`{spec}`: expected hash:K/N or slice:K/N with 1 <= K <= N");
        let (kind, frac) = spec.split_once(':').ok_or_else(bad)?;
        let (k, n) = frac.split_once('/').ok_or_else(bad)?;
        let (k, n): (usize, usize) = (
            k.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if k == 0 || n == 0 || k > n {
            return Err(bad());
        }
        match kind {
            "hash" => Ok(Partition::Hash { k, n }),
            "slice" => Ok(Partition::Slice { k, n }),
            _ => Err(bad()),
        }
    }

    /// The cases of this partition, in suite order.
    pub fn select(&self, cases: Vec<Case>) -> Vec<Case> {
        self.select_by(cases, |c| &c.name)
    }

    /// [`Partition::select`] of any list of named cases (the tractor's too).
    pub fn select_by<T>(&self, cases: Vec<T>, name: impl Fn(&T) -> &str) -> Vec<T> {
        match *self {
            Partition::Hash { k, n } => cases
                .into_iter()
                .filter(|c| (fnv1a(name(c).as_bytes()) % n as u64) as usize == k - 1)
                .collect(),
            Partition::Slice { k, n } => {
                let len = cases.len();
                let (from, to) = (len * (k - 1) / n, len * k / n);
                cases.into_iter().skip(from).take(to - from).collect()
            }
        }
    }
}

/// FNV-1a, 64 bit: a hash with a published definition, the same on every machine and release.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(n: usize) -> Vec<Case> {
        let file =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../cases/garage/n-to-d.toml");
        let base = crate::case::load_paths(&[file]).unwrap();
        (0..n)
            .map(|i| {
                let mut c = base[0].clone();
                c.name = format!("case-{i}");
                c
            })
            .collect()
    }

    #[test]
    fn every_case_is_in_exactly_one_partition() {
        let cases = names(50);
        for parts in [1, 2, 3, 7] {
            for kind in ["hash", "slice"] {
                let mut seen: Vec<String> = (1..=parts)
                    .flat_map(|k| {
                        Partition::parse(&format!("{kind}:{k}/{parts}"))
                            .unwrap()
                            .select(cases.clone())
                    })
                    .map(|c| c.name)
                    .collect();
                seen.sort();
                let mut all: Vec<String> = cases.iter().map(|c| c.name.clone()).collect();
                all.sort();
                assert_eq!(seen, all, "{kind} {parts}");
            }
        }
    }

    #[test]
    fn a_hashed_case_stays_in_its_bucket_when_others_are_added() {
        let p = Partition::parse("hash:2/4").unwrap();
        let few: Vec<String> = p.select(names(20)).into_iter().map(|c| c.name).collect();
        let more: Vec<String> = p.select(names(60)).into_iter().map(|c| c.name).collect();
        assert!(few.iter().all(|n| more.contains(n)));
        // FNV-1a's published test vector.
        assert_eq!(fnv1a(b"a"), 0xaf63_dc4c_8601_ec8c);
    }

    #[test]
    fn bad_specs_say_what_is_expected() {
        for bad in [
            "hash:0/3", "hash:4/3", "slice:1", "mod:1/2", "hash:a/b", "hash:1/0",
        ] {
            assert!(
                Partition::parse(bad)
                    .unwrap_err()
                    .contains("expected hash:K/N"),
                "{bad}"
            );
        }
    }
}
