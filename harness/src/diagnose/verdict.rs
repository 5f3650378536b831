//! What a diagnosis concludes, as a type (the JSON `verdict` is its snake-case name).

use serde::Serialize;

/// The verdict of a diagnosis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// One candidate explains the deficiency, and no other comes close.
    Cause,
    /// Several candidates explain it equally well; the data cannot tell them apart.
    Ambiguous,
    /// The model's error is at the level of the measurement noise.
    NoDeficiency,
    /// There is a deficiency beyond the noise, and no candidate (nor a chain of them)
    /// removes a significant share of it; the residual signature says where it lives.
    Unexplained,
}

impl Verdict {
    /// The name in the JSON and the text report.
    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::Cause => "cause",
            Verdict::Ambiguous => "ambiguous",
            Verdict::NoDeficiency => "no_deficiency",
            Verdict::Unexplained => "unexplained",
        }
    }
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl PartialEq<&str> for Verdict {
    fn eq(&self, other: &&str) -> bool {
        self.as_str() == *other
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_json_names_are_the_documented_ones() {
        for (v, name) in [
            (Verdict::Cause, "cause"),
            (Verdict::Ambiguous, "ambiguous"),
            (Verdict::NoDeficiency, "no_deficiency"),
            (Verdict::Unexplained, "unexplained"),
        ] {
            assert_eq!(serde_json::to_string(&v).unwrap(), format!("\"{name}\""));
            assert_eq!(v.to_string(), name);
        }
    }
}
