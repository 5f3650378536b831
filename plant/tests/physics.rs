//! The plant against closed forms and the seed's figures.

mod common;

use nalgebra::{DMatrix, SVD};
use plant::brakes::BrakeParams;
use plant::element::Element;
use plant::gear_train::{chart, OUTPUT, TURBINE};
use plant::hydraulics::{Channel, ChannelParams, SolenoidParams, StepConditions};
use plant::{InitialConditions, Plant, PlantInputs};

const SHIFT_ELEMENTS: [Element; 5] = [
    Element::Ud,
    Element::Od,
    Element::B26,
    Element::C35r,
    Element::Lr,
];

#[test]
fn speed_ratio_equals_gear_ratio_at_steady_state() {
    let ratios = common::seed_vehicle().gearbox.ratios;
    for gear in 1..=6i8 {
        let applied = chart(gear).unwrap();
        // In D, 1st is UD + F1: LR stays off and the one-way clutch holds under drive.
        let applied: Vec<Element> = if gear == 1 {
            vec![Element::Ud]
        } else {
            applied.to_vec()
        };
        let speed = 2.0 + 4.0 * gear as f64;
        let (mut p, mut inp) = common::plant(speed, gear, &applied);
        inp.throttle_frac = 0.25;
        for _ in 0..3000 {
            p.step(&inp).unwrap();
        }
        let x = p.speeds();
        let ratio = x[TURBINE] / x[OUTPUT];
        let want = ratios[gear as usize - 1];
        assert!(
            ((ratio - want) / want).abs() < 1e-6,
            "gear {gear}: TISS/TOSS {ratio} vs {want}"
        );
    }
    // Reverse: 35R + LR, the output turns backwards.
    let (mut p, mut inp) = common::plant(0.0, -1, &[Element::C35r, Element::Lr]);
    inp.throttle_frac = 0.2;
    for _ in 0..3000 {
        p.step(&inp).unwrap();
    }
    let x = p.speeds();
    assert!(x[OUTPUT] < -1.0, "reverse moves backwards");
    assert!((x[TURBINE] / x[OUTPUT] + 3.385).abs() < 3.385e-6);
    assert!(p.signals().speed_mps < 0.0);
}

#[test]
fn neutral_coast_down_matches_the_analytic_solution() {
    let mut v = common::seed_vehicle();
    v.body.f1_n_per_mps = 0.0;
    v.gearbox.spin_loss_nms_per_rad = 0.0;
    v.gearbox.b26_drum_inertia_kgm2 = 0.0;
    v.gearbox.lr_drum_inertia_kgm2 = 0.0;
    let r = v.tire.rolling_radius_m;
    let fd = v.gearbox.final_drive;
    // Everything that turns with the wheels adds to the mass the road load decelerates.
    let m_eff = v.body.mass_kg
        + (v.tire.driven_wheel_inertia_kgm2
            + v.tire.undriven_wheel_inertia_kgm2
            + v.gearbox.output_inertia_kgm2 * fd * fd)
            / (r * r);
    let (f0, f2) = (v.body.f0_n, v.body.f2_n_per_mps2);
    let v0 = 30.0;
    let mut p = Plant::new(
        v,
        1e-3,
        InitialConditions {
            speed_mps: v0,
            gear: 0,
            throttle_frac: 0.0,
        },
    )
    .unwrap();
    let inp = PlantInputs {
        solenoid_current_a: common::currents(&[]),
        ..PlantInputs::default()
    };
    p.settle_hydraulics(&inp.solenoid_current_a, inp.tft_c);
    let a = (f0 / f2).sqrt();
    let c0 = (v0 / a).atan();
    let rate = (f0 * f2).sqrt() / m_eff;
    let mut worst: f64 = 0.0;
    for i in 1..=60_000 {
        p.step(&inp).unwrap();
        let t = i as f64 * 1e-3;
        let analytic = a * (c0 - rate * t).tan();
        if analytic < 3.0 {
            break;
        }
        if i % 100 == 0 {
            let rel = (p.signals().speed_mps - analytic) / analytic;
            worst = worst.max(rel.abs());
        }
    }
    assert!(
        worst < 0.005,
        "coast-down deviates {:.3} % from m dv/dt = -(F0 + F2 v^2)",
        worst * 100.0
    );
}

#[test]
fn brake_formula_reproduces_seed_table_1() {
    let b: BrakeParams = common::seed_vehicle().brakes;
    let figure = b.seed_figure_nm(33.0);
    assert!((figure - 1989.90).abs() < 0.01, "brake figure {figure}");
    let (front, rear) = b.wheel_torques_nm(33.0);
    assert!(
        (front - 1707.06).abs() < 0.01 && (rear - 548.16).abs() < 0.01,
        "{front} {rear}"
    );
}

#[test]
fn converter_stall_gives_the_stall_torque_ratio_and_speed() {
    let veh = common::seed_vehicle();
    let (mut p, mut inp) = common::plant(0.0, 1, &[Element::Ud]);
    inp.brake_switch = true;
    inp.brake_pedal_force_n = 500.0 * 9.81; // far more than the engine can turn
    for _ in 0..300 {
        p.step(&inp).unwrap();
    }
    inp.throttle_frac = 1.0;
    for _ in 0..5000 {
        p.step(&inp).unwrap();
    }
    let s = p.signals();
    assert!(
        s.turbine_rad_s.abs() < 0.05,
        "turbine held at stall: {}",
        s.turbine_rad_s
    );
    // Stall: engine torque equals impeller torque (n / K(0))^2 and the turbine gets TR(0) times it.
    let tr0 = veh.converter.torque_ratio.eval(0.0);
    let k0 = veh.converter.k_factor.eval(0.0);
    let rpm = s.engine_rad_s * 30.0 / std::f64::consts::PI;
    let impeller = (rpm / k0).powi(2);
    assert!((s.turbine_torque_nm / impeller - tr0).abs() < 1e-3);
    assert!(
        ((s.engine_torque_nm - impeller) / impeller).abs() < 0.01,
        "engine {} impeller {}",
        s.engine_torque_nm,
        impeller
    );
    // Independent: the stall speed solves full_load(n) = (n / K0)^2 (pedal map ends at 1).
    let (mut lo, mut hi) = (1000.0, 5000.0);
    for _ in 0..60 {
        let mid: f64 = 0.5 * (lo + hi);
        if veh.engine.full_load.eval(mid) > (mid / k0).powi(2) {
            lo = mid
        } else {
            hi = mid
        }
    }
    assert!(
        (rpm - lo).abs() < 15.0,
        "stall speed {rpm} rpm, expected {lo}"
    );
}

#[test]
fn valve_rise_time_is_first_order() {
    let tau = 0.02;
    let mut ch = Channel::new(&ChannelParams {
        solenoid: SolenoidParams {
            current_ma: vec![0.0, 850.0],
            up_kpa: vec![0.0, 500.0],
            down_kpa: vec![0.0, 500.0],
        },
        gain: 0.4,
        preload_kpa: 90.0,
        fill_time_s: 0.1,
        exhaust_time_s: 0.05,
    })
    .unwrap();
    ch.settle(0.0, 1.0);
    let dt = 1e-5;
    let (mut t10, mut t90) = (None, None);
    for i in 1..=20_000 {
        ch.step(850.0, &StepConditions::new(dt, tau, 1.0, 1.0, 400.0));
        let t = i as f64 * dt;
        if t10.is_none() && ch.control_kpa() >= 50.0 {
            t10 = Some(t)
        }
        if t90.is_none() && ch.control_kpa() >= 450.0 {
            t90 = Some(t)
        }
    }
    let rise = t90.unwrap() - t10.unwrap();
    let expected = tau * 9f64.ln();
    assert!(
        (rise - expected).abs() < 2.0 * dt,
        "10-90 % rise {rise} s vs {expected} s"
    );
}

/// Speeds the constraints of `set` imply: the null space of their rows over (turbine,
/// output, internal).
fn null_space(p: &Plant, set: &[Element]) -> DMatrix<f64> {
    // Pad with zero rows to 3 x 3 so the SVD yields a full right basis.
    let mut rows: Vec<f64> = set
        .iter()
        .flat_map(|&e| p.kinematics().row(e)[1..].to_vec())
        .collect();
    rows.resize(rows.len().max(9), 0.0);
    let a = DMatrix::from_row_slice(rows.len() / 3, 3, &rows);
    let svd = SVD::new(a.clone(), true, true);
    let v_t = svd.v_t.unwrap();
    let rank = svd.singular_values.iter().filter(|s| **s > 1e-9).count();
    v_t.rows(rank, 3 - rank).transpose()
}

#[test]
fn every_combination_of_applied_elements_is_physical() {
    let mut sets: Vec<Vec<Element>> = vec![vec![]];
    for (i, &a) in SHIFT_ELEMENTS.iter().enumerate() {
        sets.push(vec![a]);
        for (j, &b) in SHIFT_ELEMENTS.iter().enumerate().skip(i + 1) {
            sets.push(vec![a, b]);
            for &c in SHIFT_ELEMENTS.iter().skip(j + 1) {
                sets.push(vec![a, b, c]);
            }
        }
    }
    assert_eq!(sets.len(), 26);
    let ratios = common::seed_vehicle().gearbox.ratios;
    let v0 = 4.0;
    for set in &sets {
        let (mut p, mut inp) = common::plant(v0, 0, set);
        inp.throttle_frac = 0.1;
        for i in 0..10_000 {
            p.step(&inp)
                .unwrap_or_else(|e| panic!("{set:?}: {e} at step {i}"));
        }
        let x = p.speeds();
        let s = p.signals();
        // Friction law: every applied element either sticks within its capacity or slips
        // at its capacity with its torque resisting the slip.
        let mut stuck = Vec::new();
        for &e in set {
            let (slip, torque, cap) = (
                s.element_slip_rad_s[e.index()],
                s.element_torque_nm[e.index()],
                s.element_capacity_nm[e.index()],
            );
            assert!(cap > 100.0, "{set:?}: {e:?} applied but capacity {cap}");
            if slip.abs() < 1e-6 {
                assert!(
                    torque.abs() <= cap * (1.0 + 1e-9),
                    "{set:?}: {e:?} sticks beyond capacity"
                );
                stuck.push(e);
            } else {
                assert!(
                    (torque - cap * slip.signum()).abs() < 1e-6 * cap,
                    "{set:?}: {e:?} slips {slip} with torque {torque} / cap {cap}"
                );
            }
        }
        // The speeds lie in the null space of the stuck elements' rows, and that null space
        // is what the constraints imply: dimension 3 - rank.
        let speeds = nalgebra::DVector::from_row_slice(&x[1..]);
        let null = null_space(&p, &stuck);
        let off = (&speeds - &null * (null.transpose() * &speeds)).norm();
        assert!(
            off < 1e-6 * (1.0 + speeds.norm()),
            "{set:?}: speeds {x:?} off the constraints by {off}"
        );
        match (null.ncols(), set.len()) {
            (0, _) => {
                // Three independent locked elements: the box is locked and has braked the car.
                assert!(
                    x[OUTPUT].abs() < 1e-6 && s.speed_mps.abs() < 0.05,
                    "{set:?} locked box: {x:?} v {}",
                    s.speed_mps
                );
            }
            (1, _) => {
                let n = null.column(0);
                if n[1].abs() > 1e-9 && x[OUTPUT].abs() > 1.0 {
                    let implied = n[0] / n[1];
                    assert!(
                        (x[TURBINE] / x[OUTPUT] - implied).abs() < 1e-6 * implied.abs().max(1.0),
                        "{set:?}"
                    );
                }
            }
            _ => {}
        }
        // Pairs of the apply chart make exactly the chart's ratio.
        if set.len() == 2 {
            if let Some(g) = (1..=6)
                .find(|&g| chart(g).is_some_and(|c| c.contains(&set[0]) && c.contains(&set[1])))
            {
                assert_eq!(stuck.len(), 2, "{set:?} is gear {g} and holds");
                assert!(
                    (x[TURBINE] / x[OUTPUT] - ratios[g as usize - 1]).abs() < 1e-6,
                    "{set:?}"
                );
            }
        }
        // Three elements over-constrain the 3-DOF gear train: the box brakes the car.
        if set.len() == 3 && null_space(&p, set).ncols() == 0 {
            assert!(
                s.speed_mps < 0.5 * v0,
                "{set:?}: a tied-up box must brake the car, v = {}",
                s.speed_mps
            );
        }
        if set.is_empty() {
            assert!(
                s.output_torque_nm.abs() < 5.0,
                "neutral transmits no torque"
            );
        }
    }
}

#[test]
fn first_gear_coast_overruns_the_one_way_clutch() {
    // UD only, closed throttle at speed: F1 overruns (LR slip negative), no engine braking path.
    let (mut p, inp) = common::plant(8.0, 1, &[Element::Ud]);
    for _ in 0..2000 {
        p.step(&inp).unwrap();
    }
    let s = p.signals();
    assert!(
        s.element_slip_rad_s[Element::F1.index()] < -1.0,
        "F1 overruns: {:?}",
        s.element_slip_rad_s
    );
    assert!(s.element_torque_nm[Element::F1.index()].abs() < 1e-9);
    // With LR applied (low range) the same coast is held in 1st: engine braking.
    let (mut p, inp) = common::plant(8.0, 1, &[Element::Ud, Element::Lr]);
    for _ in 0..2000 {
        p.step(&inp).unwrap();
    }
    let s = p.signals();
    assert!(s.element_slip_rad_s[Element::Lr.index()].abs() < 1e-6);
    assert!(
        s.output_torque_nm < 0.0,
        "engine braking through LR: {}",
        s.output_torque_nm
    );
}

#[test]
fn same_inputs_give_bit_identical_states() {
    let run = || {
        let (mut p, mut inp) = common::plant(5.0, 2, &[Element::Ud, Element::B26]);
        inp.throttle_frac = 0.4;
        let mut bits = Vec::new();
        for i in 0..3000 {
            if i == 1500 {
                inp.solenoid_current_a = common::currents(&[Element::Ud, Element::C35r]);
            }
            p.step(&inp).unwrap();
            bits.extend(p.speeds().map(f64::to_bits));
        }
        bits
    };
    assert_eq!(run(), run());
}

#[test]
fn a_clutch_locks_without_chatter() {
    // Rolling in "neutral with UD applied", the 2-6 brake's current ramps in over a second:
    // it slips, pulls the turbine onto the 2nd-gear line and locks. Once locked it must stay
    // locked (slip exactly zero, torque within capacity), and while it slips with capacity
    // its slip must not flip sign (a chattering friction law would).
    let (mut p, mut inp) = common::plant(8.0, 0, &[Element::Ud]);
    inp.throttle_frac = 0.15;
    let released = common::currents(&[Element::Ud]);
    let applied = common::currents(&[Element::Ud, Element::B26]);
    let i = Element::B26.index();
    let mut lock_step = None;
    let mut sign_changes = 0;
    let mut last_sign = 0.0;
    for step in 0..4000 {
        let f = (step as f64 / 1000.0).min(1.0);
        inp.solenoid_current_a[i] = released[i] + f * (applied[i] - released[i]);
        p.step(&inp).unwrap();
        let s = p.signals();
        let slip = s.element_slip_rad_s[i];
        if lock_step.is_none() {
            if slip.abs() < 1e-9 && s.element_capacity_nm[i] > 0.0 {
                lock_step = Some(step);
            } else if slip != 0.0 {
                // Only while the pack has capacity: before that the free members may cross.
                if s.element_capacity_nm[i] > 0.0 {
                    if last_sign != 0.0 && slip.signum() != last_sign {
                        sign_changes += 1;
                    }
                    last_sign = slip.signum();
                }
            }
        } else {
            assert!(
                slip.abs() < 1e-9,
                "step {step}: relocked brake slips {slip}"
            );
            assert!(s.element_torque_nm[i].abs() <= s.element_capacity_nm[i] * (1.0 + 1e-9));
        }
    }
    let lock = lock_step.expect("the 2-6 brake locks");
    assert!(
        lock > 100,
        "it slipped before locking (locked at step {lock})"
    );
    assert_eq!(
        sign_changes, 0,
        "slip changed sign {sign_changes} times before locking"
    );
    let x = p.speeds();
    assert!(
        (x[TURBINE] / x[OUTPUT] - 2.637).abs() < 1e-6,
        "2nd gear: {}",
        x[TURBINE] / x[OUTPUT]
    );
}

#[test]
fn prescribed_engine_torque_and_brake_demand_drive_the_plant() {
    // 3rd gear at 50 km/h: the engine delivers what it is told, the brakes build up to
    // the demanded torque with their lag, whatever the throttle and pedal say.
    let applied = chart(3).unwrap().to_vec();
    let (mut p, mut inp) = common::plant(50.0 / 3.6, 3, &applied);
    inp.throttle_frac = 1.0;
    inp.engine_torque_nm = Some(42.0);
    inp.brake_demand_nm = Some(1500.0);
    for _ in 0..2000 {
        p.step(&inp).unwrap();
    }
    let s = p.signals();
    assert_eq!(s.engine_torque_nm, 42.0);
    assert!(
        (s.brake_torque_nm - 1500.0).abs() < 1.0,
        "brake torque {}",
        s.brake_torque_nm
    );
    // Without the overrides the full pedal's torque comes back.
    inp.engine_torque_nm = None;
    for _ in 0..1000 {
        p.step(&inp).unwrap();
    }
    assert!(p.signals().engine_torque_nm > 150.0);
}

#[test]
fn engine_drag_and_torque_scales_act_on_the_map_and_on_a_reported_torque() {
    use plant::engine::Engine;
    let nominal = common::seed_vehicle().engine;
    let mut scaled = nominal.clone();
    scaled.drag_scale = 2.0;
    scaled.torque_scale = 0.9;
    let w = plant::units::rpm_to_rad_s(3000.0);
    let (mut a, mut b) = (Engine::new(&nominal), Engine::new(&scaled));
    // Closed throttle: the drag curve, doubled.
    a.settle(0.0, w);
    b.settle(0.0, w);
    assert!(a.torque_nm() < 0.0);
    assert!((b.torque_nm() - 2.0 * a.torque_nm()).abs() < 1e-9);
    // Wide open: the full-load curve, 0.9 of it.
    a.settle(1.0, w);
    b.settle(1.0, w);
    assert!((b.torque_nm() - 0.9 * a.torque_nm()).abs() < 1e-9);
    // A torque the ECM reports: above zero times the torque scale, below times the drag's.
    assert!((b.prescribe(100.0) - 90.0).abs() < 1e-12);
    assert!((b.prescribe(-20.0) + 40.0).abs() < 1e-12);
    assert_eq!(a.prescribe(-20.0), -20.0);
}

#[test]
fn the_coast_capacity_scale_acts_in_coast_only() {
    use plant::converter::Converter;
    let nominal = common::seed_vehicle().converter;
    let mut scaled = nominal.clone();
    scaled.coast_capacity_scale = 0.5;
    let (a, b) = (Converter::new(&nominal), Converter::new(&scaled));
    // Drive (impeller faster): unchanged.
    assert_eq!(a.torques(200.0, 100.0), b.torques(200.0, 100.0));
    // Coast (turbine faster): half.
    let (ca, cb) = (a.torques(100.0, 200.0), b.torques(100.0, 200.0));
    assert!(ca.turbine_nm < 0.0);
    assert!((cb.turbine_nm - 0.5 * ca.turbine_nm).abs() < 1e-9);
}

#[test]
fn the_inertia_scale_multiplies_every_inertia_behind_the_impeller() {
    let nominal = common::seed_vehicle();
    let mut v = nominal.clone();
    v.driveline.inertia_scale = 2.0;
    let v = v.with_inertia_scale_applied();
    assert_eq!(v.engine.inertia_kgm2, nominal.engine.inertia_kgm2);
    for (a, b) in [
        (
            v.converter.turbine_inertia_kgm2,
            nominal.converter.turbine_inertia_kgm2,
        ),
        (
            v.gearbox.output_inertia_kgm2,
            nominal.gearbox.output_inertia_kgm2,
        ),
        (
            v.gearbox.internal_inertia_kgm2,
            nominal.gearbox.internal_inertia_kgm2,
        ),
        (
            v.tire.driven_wheel_inertia_kgm2,
            nominal.tire.driven_wheel_inertia_kgm2,
        ),
        (
            v.tire.undriven_wheel_inertia_kgm2,
            nominal.tire.undriven_wheel_inertia_kgm2,
        ),
    ] {
        assert_eq!(a, 2.0 * b);
    }
    assert_eq!(v.driveline.inertia_scale, 1.0);
}
