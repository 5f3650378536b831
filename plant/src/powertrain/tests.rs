//! The derivation on small powertrains whose speeds are known in closed form, and every way a
//! description can be wrong.

use super::*;

fn desc(text: &str) -> PowertrainDescription {
    toml::from_str(text).expect("a valid description")
}

/// Engine -> clutch -> shaft with two gears, each locked to the output by one side of a
/// sleeve; a brake on the output.
const TWO_SPEED: &str = r#"
[[body]]
name = "engine"
inertia_kgm2 = 0.5
[[body]]
name = "shaft"
inertia_kgm2 = 0.02
[[body]]
name = "low_gear"
inertia_kgm2 = 0.01
[[body]]
name = "high_gear"
inertia_kgm2 = 0.004
[[body]]
name = "output"
inertia_kgm2 = 0.1
[[mesh]]
driver = "shaft"
driven = "low_gear"
ratio = 3.0
[[mesh]]
driver = "shaft"
driven = "high_gear"
ratio = 1.25
[[element]]
name = "clutch"
kind = "clutch"
a = "engine"
b = "shaft"
[[element]]
name = "low"
kind = "synchronizer"
a = "low_gear"
b = "output"
sleeve = "s"
[[element]]
name = "high"
kind = "synchronizer"
a = "high_gear"
b = "output"
sleeve = "s"
[[element]]
name = "park"
kind = "brake"
a = "output"
"#;

#[test]
fn meshes_tie_bodies_into_one_speed_each() {
    let pt = Powertrain::build(&desc(TWO_SPEED)).unwrap();
    assert_eq!(pt.dof(), 3);
    assert_eq!(pt.coordinates(), ["engine", "shaft", "output"]);
    assert_eq!(pt.body_row("low_gear").unwrap(), [0.0, 1.0 / 3.0, 0.0]);
    assert_eq!(pt.slip_row("low").unwrap(), [0.0, 1.0 / 3.0, -1.0]);
    assert_eq!(pt.slip_row("park").unwrap(), [0.0, 0.0, 1.0]);
    // Kinetic energy: the gears turn with the shaft at 1/3 and 1/1.25 of its speed.
    let m = pt.mass_matrix();
    let shaft = 0.02 + 0.01 / 9.0 + 0.004 / (1.25 * 1.25);
    assert!((m[(1, 1)] - shaft).abs() < 1e-15, "{}", m[(1, 1)]);
    assert_eq!(m[(0, 1)], 0.0);
}

#[test]
fn engaged_elements_make_a_gear_or_leave_speeds_free() {
    let pt = Powertrain::build(&desc(TWO_SPEED)).unwrap();
    let low = pt.locked(&["clutch", "low"]).unwrap();
    assert_eq!(low.free_speeds(), 1);
    assert!((low.ratio("engine", "output").unwrap() - 3.0).abs() < 1e-12);
    let high = pt.locked(&["clutch", "high"]).unwrap();
    assert!((high.ratio("engine", "output").unwrap() - 1.25).abs() < 1e-12);
    // Clutch open: engine and output turn independently, no ratio.
    let open = pt.locked(&["low"]).unwrap();
    assert_eq!(open.free_speeds(), 2);
    assert_eq!(open.ratio("engine", "output"), None);
    assert!((open.ratio("shaft", "output").unwrap() - 3.0).abs() < 1e-12);
    // Parked in gear: the engine is held too.
    let parked = pt.locked(&["clutch", "low", "park"]).unwrap();
    assert_eq!(parked.free_speeds(), 0);
    assert_eq!(parked.held("engine"), Some(true));
    assert_eq!(parked.ratio("engine", "output"), None);
}

#[test]
fn one_sleeve_engages_one_side() {
    let pt = Powertrain::build(&desc(TWO_SPEED)).unwrap();
    let err = pt.locked(&["low", "high"]).unwrap_err();
    assert_eq!(
        err.to_string(),
        "`low` and `high` are both on sleeve `s` and cannot be engaged together"
    );
    assert_eq!(
        pt.locked(&["reverse"]).unwrap_err().to_string(),
        "no element is named `reverse`"
    );
}

#[test]
fn the_same_description_gives_bit_identical_rows() {
    let a = Powertrain::build(&desc(TWO_SPEED)).unwrap();
    let b = Powertrain::build(&desc(TWO_SPEED)).unwrap();
    for e in a.elements() {
        let (ra, rb) = (a.slip_row(&e.name).unwrap(), b.slip_row(&e.name).unwrap());
        assert!(ra.iter().zip(rb).all(|(x, y)| x.to_bits() == y.to_bits()));
    }
    assert_eq!(a.mass_matrix(), b.mass_matrix());
}

/// The description with `from` replaced by `to` (once), built.
fn broken(from: &str, to: &str) -> String {
    assert!(TWO_SPEED.contains(from), "{from}");
    match Powertrain::build(&desc(&TWO_SPEED.replacen(from, to, 1))) {
        Ok(_) => panic!("{to} accepted"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn a_wrong_description_says_what_and_where() {
    assert_eq!(
        broken("driven = \"low_gear\"", "driven = \"lowgear\""),
        "mesh 1 (shaft -> lowgear): no body is named `lowgear`"
    );
    assert_eq!(
        broken("ratio = 3.0", "ratio = 0.0"),
        "mesh 1 (shaft -> low_gear): 0 is not a ratio other than 0 between two bodies"
    );
    assert_eq!(
        broken("inertia_kgm2 = 0.1", "inertia_kgm2 = -0.1"),
        "body `output` inertia_kgm2: -0.1 is not an inertia of 0 kg m^2 or more"
    );
    assert_eq!(
        broken("name = \"high_gear\"", "name = \"low_gear\""),
        "two bodies are named `low_gear`"
    );
    // A brake with a second side is said to be one, whether or not the side is a body.
    for side in ["engine", "shaft"] {
        assert_eq!(
            broken(
                "a = \"output\"\n",
                &format!("a = \"output\"\nb = \"{side}\"\n")
            ),
            format!(
                "element `park`: a brake holds one body (`a`) to the case, and `b = \"{side}\"` \
                 names a second; leave `b` out, or make it a clutch between the two"
            )
        );
    }
    assert_eq!(
        broken("name = \"park\"", "name = \"clutch\""),
        "two elements are named `clutch`"
    );
    // A third mesh from the shaft to the low gear at another ratio closes a loop.
    let looped =
        format!("{TWO_SPEED}\n[[mesh]]\ndriver = \"shaft\"\ndriven = \"low_gear\"\nratio = 2.9\n");
    assert_eq!(
        Powertrain::build(&desc(&looped)).unwrap_err().to_string(),
        "mesh 3 (shaft -> low_gear): closes a loop of meshes that asks `low_gear` to turn at two speeds"
    );
    // The same loop at the same ratio is consistent (a second path of the same gearing).
    let consistent = looped.replace("ratio = 2.9", "ratio = 3.0");
    assert_eq!(Powertrain::build(&desc(&consistent)).unwrap().dof(), 3);
    // An element between two bodies the meshes turn as one.
    let stuck = format!(
        "{TWO_SPEED}\n[[element]]\nname = \"stuck\"\nkind = \"dog\"\na = \"shaft\"\nb = \"shaft\"\n"
    );
    assert_eq!(
        Powertrain::build(&desc(&stuck)).unwrap_err().to_string(),
        "element `stuck`: the meshes already turn its two sides at one speed"
    );
    // Two meshes of 1e200 each: the far gear's speed factor underflows.
    let tiny = format!(
        "{TWO_SPEED}\n[[body]]\nname = \"far\"\ninertia_kgm2 = 0.1\n[[body]]\nname = \"farther\"\n\
         inertia_kgm2 = 0.1\n[[mesh]]\ndriver = \"shaft\"\ndriven = \"far\"\nratio = 1e200\n\
         [[mesh]]\ndriver = \"far\"\ndriven = \"farther\"\nratio = 1e200\n"
    );
    assert_eq!(
        Powertrain::build(&desc(&tiny)).unwrap_err().to_string(),
        "mesh 4 (far -> farther): 0 is not a speed factor f64 can hold (the ratios of a chain of \
         meshes multiply to it)"
    );
    let massless = TWO_SPEED.replace("inertia_kgm2 = 0.1", "inertia_kgm2 = 0.0");
    assert_eq!(
        Powertrain::build(&desc(&massless)).unwrap_err().to_string(),
        "the bodies turning with `output` have no inertia (give one of them inertia_kgm2 > 0)"
    );
    let unknown_key = TWO_SPEED.replacen("ratio = 3.0", "ratio = 3.0\nteeth = 41", 1);
    assert!(toml::from_str::<PowertrainDescription>(&unknown_key)
        .unwrap_err()
        .to_string()
        .contains("unknown field `teeth`"));
}

/// The A6's description (a gear set by its chart) as a vehicle file would state it.
fn a6_text() -> String {
    let g =
        crate::a6_powertrain::tests::gearbox(&[4.212, 2.637, 1.800, 1.386, 1.000, 0.772], 3.385);
    toml::to_string(&crate::a6_powertrain::a6_description(&g, 1.07, 0.34)).unwrap()
}

/// The A6's description with `from` replaced by `to` (once), built.
fn broken_chart(from: &str, to: &str) -> String {
    let text = a6_text();
    assert!(text.contains(from), "{from} not in\n{text}");
    match Powertrain::build(&desc(&text.replacen(from, to, 1))) {
        Ok(_) => panic!("{to} accepted"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn a_chart_that_cannot_be_a_gear_set_says_why() {
    // Seven gears fix the lever exactly; a 5th at the 4th's ratio leaves 3-5-R no slip.
    assert!(Powertrain::build(&desc(&a6_text())).is_ok());
    assert_eq!(
        broken_chart("ratio = 1.0\n", "ratio = 1.386\n"),
        "gear set `a6`: gear `5th` (od + c35r) at ratio 1.386 leaves `c35r` no finite slip: \
         a gear of the chart has the ratio of another"
    );
    // A gear over-determining the lever: OD + LR at a ratio of its own.
    let extra = format!(
        "{}\n[[gear_set.gear]]\nname = \"extra\"\nengaged = [\"od\", \"lr\"]\nratio = 2.0\n",
        a6_text()
    );
    let e = Powertrain::build(&desc(&extra)).unwrap_err().to_string();
    assert!(
        e.contains("gear `extra` (od + lr) at ratio 2: the other gears leave `lr` slipping"),
        "{e}"
    );
    assert_eq!(
        broken_chart("engaged = [\"ud\", \"od\"]", "engaged = [\"b26\", \"od\"]"),
        "gear set `a6`: `od` makes no gear with the reference `ud`, so its ratio is not known"
    );
    assert_eq!(
        broken_chart("gauge = \"od\"", "gauge = \"ud\""),
        "gear set `a6`: the gauge `ud` is the reference; name another element"
    );
    assert_eq!(
        broken_chart("engaged = [\"ud\", \"lr\"]", "engaged = [\"ud\", \"l_r\"]"),
        "gear set `a6`: gear `1st`: no element is named `l_r`"
    );
    assert_eq!(
        broken_chart("engaged = [\"ud\", \"lr\"]", "engaged = [\"ud\", \"ud\"]"),
        "gear set `a6`: gear `1st` names `ud` twice"
    );
    // 3-5-R driven from the engine instead of the set's input.
    let text = a6_text();
    let c35r = text.find("name = \"c35r\"").unwrap();
    let from_engine = format!(
        "{}{}",
        &text[..c35r],
        text[c35r..].replacen("a = \"turbine\"", "a = \"engine\"", 1)
    );
    assert_eq!(
        Powertrain::build(&desc(&from_engine)).unwrap_err().to_string(),
        "gear set `a6`: `c35r` is neither a brake nor a clutch from its input `turbine` (its a = \"engine\")"
    );
    // A member meshed to the set's output: the chart and the mesh both set its speed.
    let meshed = format!(
        "{}\n[[mesh]]\ndriver = \"output\"\ndriven = \"lr_drum\"\nratio = 2.0\n",
        a6_text()
    );
    let e = Powertrain::build(&desc(&meshed)).unwrap_err().to_string();
    assert_eq!(
        e,
        "gear set `a6`: its output `output` is meshed to a body its chart sets the speed of"
    );
    // A second set whose chart names an element of the first.
    let second = format!(
        "{}\n[[gear_set]]\nname = \"b\"\ninput = \"turbine\"\noutput = \"output\"\nreference = \"ud\"\n\
         gauge = \"od\"\n[[gear_set.gear]]\nname = \"x\"\nengaged = [\"ud\", \"od\"]\nratio = 1.4\n",
        a6_text()
    );
    assert_eq!(
        Powertrain::build(&desc(&second)).unwrap_err().to_string(),
        "gear set `b`: `ud` is in the chart of gear set `a6` too; an element belongs to one set"
    );
    assert_eq!(
        broken_chart("ratio = 4.212", "ratio = 0.0"),
        "gear set `a6`: gear `1st`: 0 is not a ratio other than 0"
    );
}
