//! Same case twice = bit-identical trace (every column, every row, compared as bits).

use harness::case::load_paths;
use harness::run::case_run::simulate;
use harness::run::suite::load_vehicles;
use harness::run::tcm_spec::TcmSpec;
use tcm::Variant;

#[test]
fn the_same_case_twice_gives_a_bit_identical_trace() {
    let dir = shiftbench_tests::cases_dir();
    let cases = load_paths(&[
        dir.join("seed/power-off-3-4.toml"),
        dir.join("drive/kickdown-6-3.toml"),
    ])
    .expect("cases load");
    let vehicles = load_vehicles(&cases).expect("vehicles load");
    for case in &cases {
        let v = &vehicles[&case.vehicle];
        let spec = TcmSpec::Reference(Variant::Reference);
        let (a, ea) = simulate(case, v, &spec);
        let (b, eb) = simulate(case, v, &spec);
        assert!(ea.is_none() && eb.is_none());
        assert_eq!(a.len(), b.len());
        assert!(a.len() > 1000);
        for (ca, cb) in a.columns().zip(b.columns()) {
            let bits_a: Vec<u64> = ca.iter().map(|v| v.to_bits()).collect();
            let bits_b: Vec<u64> = cb.iter().map(|v| v.to_bits()).collect();
            assert_eq!(bits_a, bits_b, "{}", case.name);
        }
    }
}

#[test]
fn a_different_variant_changes_the_trace() {
    // Guards the test above against comparing something that cannot differ.
    let dir = shiftbench_tests::cases_dir();
    let cases = load_paths(&[dir.join("seed/power-off-3-4.toml")]).expect("case loads");
    let vehicles = load_vehicles(&cases).expect("vehicle loads");
    let v = &vehicles[&cases[0].vehicle];
    let (a, _) = simulate(&cases[0], v, &TcmSpec::Reference(Variant::Reference));
    let (b, _) = simulate(&cases[0], v, &TcmSpec::Reference(Variant::LateRelease));
    assert_ne!(a, b);
}
