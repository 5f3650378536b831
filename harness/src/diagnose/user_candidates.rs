//! A user's own candidates (`diagnose --candidates FILE`, `calibrate --candidates FILE`):
//! a hypothesis tested like the built-in ones, fitted by least squares and cross-validated.
//!
//! ```toml
//! [[candidate]]
//! name = "pump_drag"
//! description = "the open clutches and the pump drag more than the file says"
//!
//! [[candidate.parameter]]
//! key = "gearbox.spin_loss_nms_per_rad"   # a number of the vehicle file (or an optional term)
//! min = 0.0
//! max = 0.05
//! start = 0.01                            # optional; the file's value otherwise
//! ```
//!
//! Every problem is located (`file:line:column`): an unknown field, a name that is not
//! `[a-z0-9_]+` or repeats one (a built-in's included), a key the vehicle file does not
//! have, bounds that are not finite or not increasing, a start outside them.

use std::path::Path;

use serde::Deserialize;
use toml::{Spanned, Table};

use super::candidates::{builtin, Candidate, Method};
use crate::estimation::parameters::ParamSpec;
use crate::toml_source::{LoadErrors, Located, SourceText};

/// Longest candidate name.
const MAX_NAME_LEN: usize = 64;
/// Most parameters one user candidate may fit.
const MAX_PARAMETERS: usize = 8;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    candidate: Vec<Spanned<Entry>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Entry {
    name: Spanned<String>,
    description: String,
    parameter: Vec<Spanned<Parameter>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Parameter {
    key: Spanned<String>,
    min: f64,
    max: f64,
    start: Option<f64>,
}

/// The built-in candidates followed by the ones of the file at `path`, checked against the
/// vehicle file `vehicle`.
pub fn load(path: &Path, vehicle: &Table) -> Result<Vec<Candidate>, LoadErrors> {
    let src = SourceText::read(path, "candidate file")?;
    parse(&src, vehicle)
}

/// [`load`] of a file's text.
pub fn parse(src: &SourceText, vehicle: &Table) -> Result<Vec<Candidate>, LoadErrors> {
    let file: File = src.deserialize()?;
    let mut out = builtin();
    let mut errors: Vec<Located> = Vec::new();
    if file.candidate.is_empty() {
        errors.push(src.at(0, "expected at least one [[candidate]]"));
    }
    for entry in &file.candidate {
        let e = entry.get_ref();
        let name = e.name.get_ref();
        let name_at = e.name.span().start;
        if name.is_empty()
            || name.len() > MAX_NAME_LEN
            || !name
                .chars()
                .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
        {
            errors.push(src.at(
                name_at,
                format!("candidate name `{name}`: expected 1 to {MAX_NAME_LEN} of a-z, 0-9 and _"),
            ));
            continue;
        }
        if out.iter().any(|c| &c.name == name) {
            errors.push(src.at(
                name_at,
                format!("candidate name `{name}` is taken (built-in or earlier in this file)"),
            ));
            continue;
        }
        if e.parameter.is_empty() || e.parameter.len() > MAX_PARAMETERS {
            errors.push(src.at(
                entry.span().start,
                format!(
                    "candidate `{name}`: expected 1 to {MAX_PARAMETERS} [[candidate.parameter]]"
                ),
            ));
            continue;
        }
        let mut params = Vec::new();
        for p in &e.parameter {
            match parameter_text(p.get_ref(), vehicle) {
                Ok(text) => params.push(text),
                Err((on_key, message)) => {
                    let at = if on_key {
                        p.get_ref().key.span().start
                    } else {
                        p.span().start
                    };
                    errors.push(src.at(at, message));
                }
            }
        }
        if params.len() == e.parameter.len() {
            out.push(Candidate {
                name: name.clone(),
                params,
                meaning: e.description.clone(),
                method: Method::LeastSquares,
                place_params: Vec::new(),
                engine_model: false,
                zero_is_absence: false,
                reciprocal_params: Vec::new(),
            });
        }
    }
    if errors.is_empty() {
        Ok(out)
    } else {
        Err(LoadErrors(errors))
    }
}

/// The parameter as `--param` text (`KEY=MIN:MAX@START`), checked against `vehicle`; an
/// error says whether it is the key's (else the bounds').
fn parameter_text(p: &Parameter, vehicle: &Table) -> Result<String, (bool, String)> {
    let key = p.key.get_ref();
    if ParamSpec::parse(key, vehicle).is_err() {
        return Err((
            true,
            format!("`{key}`: not a number of the vehicle file (expected a dotted key such as body.mass_kg)"),
        ));
    }
    if !(p.min.is_finite() && p.max.is_finite()) || p.min >= p.max {
        return Err((
            false,
            format!(
                "`{key}`: expected finite bounds with min < max (got {} and {})",
                p.min, p.max
            ),
        ));
    }
    let text = match p.start {
        Some(s) => format!("{key}={}:{}@{}", p.min, p.max, s),
        None => format!("{key}={}:{}", p.min, p.max),
    };
    ParamSpec::parse(&text, vehicle).map_err(|e| (false, e.to_string()))?;
    Ok(text)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vehicle() -> Table {
        "[body]\nmass_kg = 1500.0\n[gearbox]\nspin_loss_nms_per_rad = 0.01\n"
            .parse()
            .unwrap()
    }

    fn parsed(text: &str) -> Result<Vec<Candidate>, LoadErrors> {
        parse(&SourceText::new(Path::new("c.toml"), text), &vehicle())
    }

    #[test]
    fn a_user_candidate_joins_the_built_in_ones() {
        let c = parsed(
            "[[candidate]]\nname = \"pump_drag\"\ndescription = \"more drag\"\n\
             [[candidate.parameter]]\nkey = \"gearbox.spin_loss_nms_per_rad\"\nmin = 0.0\n\
             max = 0.05\nstart = 0.02\n",
        )
        .unwrap();
        assert_eq!(c.len(), builtin().len() + 1);
        let last = c.last().unwrap();
        assert_eq!(last.name, "pump_drag");
        assert_eq!(last.params, ["gearbox.spin_loss_nms_per_rad=0:0.05@0.02"]);
        assert_eq!(last.method, Method::LeastSquares);
    }

    #[test]
    fn every_problem_is_located() {
        let text = "[[candidate]]\nname = \"mass\"\ndescription = \"x\"\n\
                    [[candidate.parameter]]\nkey = \"body.mass_kg\"\nmin = 1\nmax = 2\n\
                    [[candidate]]\nname = \"ok_name\"\ndescription = \"y\"\n\
                    [[candidate.parameter]]\nkey = \"body.nothing\"\nmin = 0\nmax = 1\n\
                    [[candidate.parameter]]\nkey = \"body.mass_kg\"\nmin = 2\nmax = 1\n";
        let e = parsed(text).unwrap_err().lines();
        assert_eq!(e.len(), 3, "{e:?}");
        assert!(
            e[0].starts_with("c.toml:2:8:") && e[0].contains("taken"),
            "{e:?}"
        );
        assert!(
            e[1].starts_with("c.toml:12:7:") && e[1].contains("body.nothing"),
            "{e:?}"
        );
        assert!(
            e[2].starts_with("c.toml:15:1:") && e[2].contains("min < max"),
            "{e:?}"
        );
        let e = parsed("[[candidate]]\nname = \"x\"\ncolour = 1\n")
            .unwrap_err()
            .lines();
        assert!(
            e[0].starts_with("c.toml:3:1:") && e[0].contains("colour"),
            "{e:?}"
        );
        let e = parsed("[[candidate]]\nname = \"Bad Name\"\ndescription = \"d\"\nparameter = []\n")
            .unwrap_err()
            .lines();
        assert!(e[0].contains("expected 1 to 64"), "{e:?}");
    }
}
