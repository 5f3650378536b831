//! The 6-speed of the Delphi seeds (the A6 family) as a powertrain description: its bodies
//! with their inertias, its shift elements by the side each holds or drives, and its gear set
//! by the apply chart and ratios ([`crate::powertrain::GearSetDesc`]: the seeds give the
//! ratios and the chart, not the tooth counts). The plant's slip rows and mass matrix come
//! from [`crate::powertrain::Powertrain::build`] on it, the same derivation the tractor's
//! meshes go through.
//!
//! The A6 spans two axes (a compound set on the input shaft, an underdrive set on the
//! transfer shaft), so its members do not all turn at one speed in any gear: its 5th is 1.000
//! with UD open and slipping. The chart's lever has the four speeds engine, turbine, output
//! and the set's internal speed `u = w_q - w_in` (`q` the member UD drives).

use crate::gear_train::{chart, GearboxParams};
use crate::powertrain::{
    BodyDesc, ChartGearDesc, ElementDesc, ElementKind, GearSetDesc, Powertrain,
    PowertrainDescription,
};
use crate::Element;

/// The gears of the chart in the order the derivation sweeps them (1st-6th, then R), their
/// names as the description gives them.
const GEARS: [(i8, &str); 7] = [
    (1, "1st"),
    (2, "2nd"),
    (3, "3rd"),
    (4, "4th"),
    (5, "5th"),
    (6, "6th"),
    (-1, "R"),
];

/// The A6's description for these gearbox parameters and the engine's and turbine's
/// inertias (their bodies carry them; the converter and the engine act on them).
pub fn a6_description(
    gearbox: &GearboxParams,
    engine_kgm2: f64,
    turbine_kgm2: f64,
) -> PowertrainDescription {
    let body = |name: &str, inertia_kgm2: f64| BodyDesc {
        name: name.into(),
        inertia_kgm2,
    };
    // The order is the mass matrix's summation order and the coordinates'.
    let bodies = vec![
        body("engine", engine_kgm2),
        body("turbine", turbine_kgm2),
        body("output", gearbox.output_inertia_kgm2),
        body("ud_member", gearbox.internal_inertia_kgm2),
        body("od_member", 0.0),
        body("b26_drum", gearbox.b26_drum_inertia_kgm2),
        body("c35r_member", 0.0),
        body("lr_drum", gearbox.lr_drum_inertia_kgm2),
    ];
    let element = |e: Element, kind: ElementKind, a: &str, b: Option<&str>| ElementDesc {
        name: e.name().into(),
        kind,
        a: a.into(),
        b: b.map(Into::into),
        sleeve: None,
    };
    let elements = vec![
        element(
            Element::Ud,
            ElementKind::Clutch,
            "turbine",
            Some("ud_member"),
        ),
        element(
            Element::Od,
            ElementKind::Clutch,
            "turbine",
            Some("od_member"),
        ),
        element(Element::B26, ElementKind::Brake, "b26_drum", None),
        element(
            Element::C35r,
            ElementKind::Clutch,
            "turbine",
            Some("c35r_member"),
        ),
        element(Element::Lr, ElementKind::Brake, "lr_drum", None),
        element(Element::Tcc, ElementKind::Clutch, "engine", Some("turbine")),
        element(Element::F1, ElementKind::OneWay, "lr_drum", None),
        element(Element::Park, ElementKind::Brake, "output", None),
    ];
    let gears = GEARS
        .iter()
        .map(|&(gear, name)| {
            let [a, b] = chart(gear).expect("a gear of the chart");
            ChartGearDesc {
                name: name.into(),
                engaged: [a.name().into(), b.name().into()],
                ratio: match gear {
                    -1 => -gearbox.reverse_ratio,
                    g => gearbox.ratios[g as usize - 1],
                },
            }
        })
        .collect();
    PowertrainDescription {
        bodies,
        meshes: Vec::new(),
        elements,
        gear_sets: vec![GearSetDesc {
            name: "a6".into(),
            input: "turbine".into(),
            output: "output".into(),
            reference: Element::Ud.name().into(),
            gauge: Element::Od.name().into(),
            gears,
        }],
    }
}

/// The A6's powertrain for a vehicle's parameters (inertias as the vehicle file and its
/// scale give them).
pub fn a6_powertrain(params: &crate::VehicleParams) -> Result<Powertrain, String> {
    crate::gear_train::check_ratios(&params.gearbox.ratios, params.gearbox.reverse_ratio)?;
    Powertrain::build(&a6_description_of(params)).map_err(|e| e.to_string())
}

/// The A6's description for a vehicle's parameters: its `[gearbox]`, the engine's and the
/// turbine's inertias.
pub fn a6_description_of(params: &crate::VehicleParams) -> PowertrainDescription {
    a6_description(
        &params.gearbox,
        params.engine.inertia_kgm2,
        params.converter.turbine_inertia_kgm2,
    )
}

#[cfg(test)]
pub(crate) mod tests {
    use nalgebra::{Matrix4, Vector4};

    use super::*;
    use crate::gear_train::{Kinematics, DOF, ENGINE, INTERNAL, OUTPUT, TURBINE};
    use crate::ELEMENT_COUNT;

    const A6: [f64; 6] = [4.212, 2.637, 1.800, 1.386, 1.000, 0.772];
    const REVERSE: f64 = 3.385;

    /// The seed vehicle's gearbox with these ratios.
    pub(crate) fn gearbox(ratios: &[f64; 6], reverse_ratio: f64) -> GearboxParams {
        GearboxParams {
            ratios: *ratios,
            reverse_ratio,
            final_drive: 3.195,
            output_inertia_kgm2: 0.08,
            internal_inertia_kgm2: 0.05,
            b26_drum_inertia_kgm2: 0.03,
            lr_drum_inertia_kgm2: 0.04,
            spin_loss_nms_per_rad: 0.008,
            park_engage_below_kph: 5.0,
            mesh_efficiency: 1.0,
        }
    }

    fn powertrain(ratios: &[f64; 6], reverse_ratio: f64) -> Powertrain {
        Powertrain::build(&a6_description(&gearbox(ratios, reverse_ratio), 1.07, 0.34))
            .expect("the A6 builds")
    }

    /// The A6's slip rows through its description.
    pub(crate) fn kinematics(ratios: &[f64; 6], reverse_ratio: f64) -> Kinematics {
        Kinematics::from_powertrain(&powertrain(ratios, reverse_ratio)).expect("the A6's rows")
    }

    /// The closed form of the notes (plant-facts.md), as the plant had it written out before
    /// its gear train became a description: the reference the derivation must give bit for
    /// bit.
    fn closed_form(ratios: &[f64; 6], reverse_ratio: f64) -> [[f64; DOF]; ELEMENT_COUNT] {
        let [r1, r2, r3, r4, r5, r6] = *ratios;
        let rr = -reverse_ratio;
        let c_od = 1.0;
        let c_35r = c_od * (r3 - r5) / (r4 - r5);
        let c_26 = c_od * (r2 - r6) / (r4 - r6);
        let u_rev = (r3 - rr) / c_35r;
        let c_lr = (r1 - rr) / u_rev;
        let mut rows = [[0.0; DOF]; ELEMENT_COUNT];
        rows[Element::Ud.index()] = [0.0, 0.0, 0.0, -1.0];
        rows[Element::Od.index()] = [0.0, 1.0, -r4, c_od];
        rows[Element::B26.index()] = [0.0, 1.0, -r2, c_26];
        rows[Element::C35r.index()] = [0.0, 1.0, -r3, c_35r];
        rows[Element::Lr.index()] = [0.0, 1.0, -r1, c_lr];
        rows[Element::Tcc.index()] = [1.0, -1.0, 0.0, 0.0];
        rows[Element::F1.index()] = rows[Element::Lr.index()];
        rows[Element::Park.index()] = [0.0, 0.0, 1.0, 0.0];
        rows
    }

    /// Ratio sets: the A6MF's and three made up (a lower 1st, wide, close).
    const RATIO_SETS: [([f64; 6], f64); 4] = [
        (A6, REVERSE),
        ([4.651, 2.831, 1.842, 1.386, 1.000, 0.772], 3.393),
        ([5.1, 2.9, 1.9, 1.4, 1.05, 0.69], 4.0),
        ([3.9, 2.4, 1.6, 1.25, 0.95, 0.8], 2.9),
    ];

    #[test]
    fn the_description_gives_the_closed_form_bit_for_bit() {
        for (ratios, reverse) in RATIO_SETS {
            let k = kinematics(&ratios, reverse);
            let expected = closed_form(&ratios, reverse);
            for e in Element::ALL {
                let bits = |r: &[f64; DOF]| r.map(f64::to_bits);
                assert_eq!(
                    bits(k.row(e)),
                    bits(&expected[e.index()]),
                    "{e:?} {ratios:?}: {:?} against {:?}",
                    k.row(e),
                    expected[e.index()]
                );
            }
        }
    }

    #[test]
    fn the_mass_matrix_is_the_lumped_one_bit_for_bit() {
        // The plant's mass matrix before: engine, turbine and output on their speeds, the
        // UD-driven member at w_in + u, the two drums at their brakes' slips.
        let g = gearbox(&A6, REVERSE);
        let rows = closed_form(&A6, REVERSE);
        let mut m = Matrix4::<f64>::zeros();
        m[(ENGINE, ENGINE)] = 1.07;
        m[(TURBINE, TURBINE)] += 0.34;
        m[(OUTPUT, OUTPUT)] += g.output_inertia_kgm2;
        let q = Vector4::new(0.0, 1.0, 0.0, 1.0);
        m += q * q.transpose() * g.internal_inertia_kgm2;
        for (e, jd) in [
            (Element::B26, g.b26_drum_inertia_kgm2),
            (Element::Lr, g.lr_drum_inertia_kgm2),
        ] {
            let a = Vector4::from_row_slice(&rows[e.index()]);
            m += a * a.transpose() * jd;
        }
        let built = powertrain(&A6, REVERSE).mass_matrix();
        for r in 0..DOF {
            for c in 0..DOF {
                assert_eq!(built[(r, c)].to_bits(), m[(r, c)].to_bits(), "({r}, {c})");
            }
        }
    }

    #[test]
    fn every_gear_of_the_chart_turns_at_its_ratio_through_the_null_space() {
        // The general machinery (null space of the engaged rows), not the chart's own sweep.
        let pt = powertrain(&A6, REVERSE);
        assert_eq!(
            pt.coordinates(),
            ["engine", "turbine", "output", "a6.internal"]
        );
        for (gear, name) in GEARS {
            let [a, b] = chart(gear).unwrap();
            let locked = pt.locked(&[a.name(), b.name()]).unwrap();
            assert_eq!(locked.free_speeds(), 2, "{name}: the engine turns freely");
            let expected = if gear > 0 {
                A6[gear as usize - 1]
            } else {
                -REVERSE
            };
            let ratio = locked.ratio("turbine", "output").unwrap();
            assert!((ratio - expected).abs() < 1e-9, "{name}: {ratio}");
            // The drums and members the chart turns: LR's drum is still in 1st and R.
            assert_eq!(
                locked.held("lr_drum"),
                Some(gear == 1 || gear == -1),
                "{name}"
            );
        }
        // The UD-driven member turns with the turbine whenever UD is engaged.
        let third = pt.locked(&["ud", "c35r"]).unwrap();
        assert!((third.ratio("ud_member", "turbine").unwrap() - 1.0).abs() < 1e-12);
        assert_eq!(pt.body_row("ud_member").unwrap()[INTERNAL], 1.0);
    }

    #[test]
    fn the_description_round_trips_through_a_vehicle_file() {
        let desc = a6_description(&gearbox(&A6, REVERSE), 1.07, 0.34);
        let text = toml::to_string(&desc).unwrap();
        assert!(text.contains("[[gear_set.gear]]"), "{text}");
        let back: PowertrainDescription = toml::from_str(&text).unwrap();
        assert_eq!(back, desc);
    }
}
