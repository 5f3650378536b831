//! The file name a case's outputs take from its name (the trace `<stem>.csv`, a bus log): one
//! rule for every writer and for the loader's check that no two cases share a file.

/// Longest stem, bytes: with `.csv` and the writer's temporary `.<stem>.csv.tmp.<pid>.<n>`
/// it stays within the 255 bytes a file name may have.
pub const MAX_STEM_BYTES: usize = 200;

/// The stem of case `case_name`'s files: every character other than ASCII letters, digits,
/// `_ . + = , -` and brackets becomes `_`; a leading `.` also becomes `_` (no hidden files,
/// no `..`), and an empty name becomes `_`.
pub fn stem(case_name: &str) -> String {
    let mut name: String = case_name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "_.+=,-[]".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect();
    if name.starts_with('.') {
        name.replace_range(0..1, "_");
    }
    if name.is_empty() {
        name.push('_');
    }
    name
}

/// What two stems are compared by: file systems that ignore case (macOS, Windows) would
/// put `A` and `a` in one file.
pub fn clash_key(stem: &str) -> String {
    stem.to_ascii_lowercase()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_that_differ_only_in_replaced_characters_or_case_clash() {
        assert_eq!(stem(".x"), "_x");
        assert_eq!(stem("_x"), "_x");
        assert_eq!(stem("a b/c"), "a_b_c");
        assert_eq!(stem(""), "_");
        assert_eq!(clash_key(&stem("Upshift")), clash_key(&stem("upshift")));
    }
}
