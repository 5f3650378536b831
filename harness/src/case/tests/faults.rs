//! `[[fault]]` tables: the model they give and their located errors.

use super::{load_ok, only_error, HEADER};
use fault_injection::{FaultKind, Pattern, Pin};

fn src(body: &str) -> String {
    format!("{HEADER}{body}")
}

#[test]
fn faults_of_every_shape_load() {
    let cases = load_ok(&src(
        "[[fault]]\npin = \"tiss\"\nkind = \"open\"\nfrom_s = 3\n\
         [[fault]]\npin = \"sol_ud\"\nkind = \"pin_to_pin\"\nto = \"sol_c35r\"\nfrom_s = 1\nuntil_s = 2\n\
         [[fault]]\npin = \"toss\"\nkind = \"short_to_ground\"\nfrom_s = 0\nperiod_s = 0.1\non_s = 0.02\n\
         [[fault]]\npin = \"tft\"\nkind = \"short_to_battery\"\nfrom_s = 0\nduty = 0.5\nseed = 9\n",
    ));
    let f = &cases[0].faults;
    assert_eq!(f.len(), 4);
    assert_eq!(
        (f[0].pin, f[0].kind, f[0].until_s),
        (Pin::Tiss, FaultKind::Open, f64::INFINITY)
    );
    assert_eq!(f[1].kind, FaultKind::PinToPin(Pin::SolC35r));
    assert_eq!(f[1].until_s, 2.0);
    assert_eq!(
        f[2].pattern,
        Pattern::Periodic {
            period_s: 0.1,
            on_s: 0.02
        }
    );
    assert_eq!(
        f[3].pattern,
        Pattern::Chatter {
            slot_s: 0.005,
            duty: 0.5,
            seed: 9
        }
    );
}

#[test]
fn an_unknown_pin_is_named_with_the_pins() {
    let (line, col, msg) = only_error(&src(
        "[[fault]]\npin = \"tis\"\nkind = \"open\"\nfrom_s = 1\n",
    ));
    assert_eq!((line, col), (6, 7));
    assert!(
        msg.starts_with("`pin` = \"tis\" is not a break-out box pin; expected one of: tiss, toss"),
        "{msg}"
    );
    assert!(msg.ends_with("did you mean `tiss`?"), "{msg}");
}

#[test]
fn shorting_unlike_circuits_is_refused() {
    let (line, _, msg) = only_error(&src(
        "[[fault]]\npin = \"tiss\"\nkind = \"pin_to_pin\"\nto = \"sol_ud\"\nfrom_s = 1\n",
    ));
    assert_eq!(line, 5);
    assert!(msg.contains("different kinds of circuit"), "{msg}");
}

#[test]
fn chatter_needs_an_explicit_seed_and_patterns_do_not_mix() {
    let (line, _, msg) = only_error(&src(
        "[[fault]]\npin = \"tiss\"\nkind = \"open\"\nfrom_s = 1\nduty = 0.3\n",
    ));
    assert_eq!(line, 5);
    assert!(msg.contains("missing required key `seed`"), "{msg}");
    let (_, _, msg) = only_error(&src(
        "[[fault]]\npin = \"tiss\"\nkind = \"open\"\nfrom_s = 1\nduty = 0.3\nseed = 1\nperiod_s = 1\non_s = 0.5\n",
    ));
    assert!(msg.contains("mixes a periodic contact"), "{msg}");
}

#[test]
fn a_fault_after_the_end_and_an_unknown_dtc_are_located() {
    let (line, col, msg) = only_error(&src(
        "[[fault]]\npin = \"tiss\"\nkind = \"open\"\nfrom_s = 50\n",
    ));
    assert_eq!((line, col), (8, 10));
    assert!(msg.contains("not before the end of the case"), "{msg}");
    let (line, col, msg) = only_error(&src(
        "[[check]]\nname = \"d\"\nkind = \"dtc\"\ncode = \"P0716\"\n",
    ));
    assert_eq!((line, col), (8, 8));
    assert!(
        msg.contains("not a DTC of the bench's vocabulary")
            && msg.contains("`unlisted`")
            && msg.contains("did you mean `P0715`?"),
        "{msg}"
    );
}
