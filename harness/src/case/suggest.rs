//! "Did you mean" suggestions: the nearest candidate by edit distance, when it is close.

/// Edit distance between two strings, in characters: insertions, deletions, substitutions
/// and transpositions of neighbours (`gera` -> `gear` is one edit).
pub(crate) fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    // d[i][j]: distance between a[..i] and b[..j].
    let mut d = vec![vec![0usize; b.len() + 1]; a.len() + 1];
    for (i, row) in d.iter_mut().enumerate() {
        row[0] = i;
    }
    for (j, cell) in d[0].iter_mut().enumerate() {
        *cell = j;
    }
    for i in 1..=a.len() {
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let mut best = (d[i - 1][j] + 1)
                .min(d[i][j - 1] + 1)
                .min(d[i - 1][j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                best = best.min(d[i - 2][j - 2] + 1);
            }
            d[i][j] = best;
        }
    }
    d[a.len()][b.len()]
}

/// The candidate nearest to `word`, if it is close enough to be a plausible typo.
pub(crate) fn nearest<'c>(
    word: &str,
    candidates: impl IntoIterator<Item = &'c str>,
) -> Option<&'c str> {
    let len = word.chars().count();
    let limit = ((len + 1) / 3).max(1);
    candidates
        .into_iter()
        .map(|c| (edit_distance(word, c), c))
        .filter(|&(d, _)| d <= limit && d < len)
        .min_by_key(|&(d, _)| d)
        .map(|(_, c)| c)
}

/// `"; did you mean `x`?"` for the nearest close candidate, or an empty string.
pub(crate) fn did_you_mean<'c>(
    word: &str,
    candidates: impl IntoIterator<Item = &'c str>,
) -> String {
    nearest(word, candidates).map_or_else(String::new, |c| format!("; did you mean `{c}`?"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distance_counts_edits() {
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(edit_distance("gear", "gear"), 0);
        assert_eq!(edit_distance("gera", "gear"), 1);
        assert_eq!(edit_distance("flair", "flare"), 2);
        assert_eq!(edit_distance("windw_s", "window_s"), 1);
    }

    #[test]
    fn suggests_only_close_candidates() {
        let names = ["gear", "gear_cmd", "tiss_rpm"];
        assert_eq!(nearest("geer", names), Some("gear"));
        assert_eq!(nearest("banana", names), None);
        assert_eq!(nearest("q", ["t"]), None, "one-letter words are not typos");
        assert_eq!(did_you_mean("tis_rpm", names), "; did you mean `tiss_rpm`?");
        assert_eq!(did_you_mean("zzzzzz", names), "");
    }
}
