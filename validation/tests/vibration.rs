//! Natural frequencies of square plates at the defaults (BENCHMARKS.md 1.5, NAFEMS FV12)
//! and the buckling loads of the simply supported one:
//! under refinement every mode comes nearer its reference, with no spurious mode among
//! the tabulated ones. The finer levels and the limits are in docs/validation.md
//! (`cargo run --release --example vibration`).

use shellsph_validation::CaseOptions;
use shellsph_validation::vibration::{
    InPlane, PlateEdges, nafems_fv12, plate_buckling, plate_layouts, square_plate,
};

/// Errors of each mode at 16 and 24 intervals fall, and at 24 they are within `tol`.
fn approaches(
    rows16: &[shellsph_validation::Measurement],
    rows24: &[shellsph_validation::Measurement],
    tol: f64,
) {
    for (a, b) in rows16.iter().zip(rows24) {
        let (e16, e24) = (a.rel_error(), b.rel_error());
        assert!(
            e24.abs() < e16.abs() || e24.abs() < 1e-3,
            "{} {}: {:+.2} % at 16, {:+.2} % at 24 intervals",
            b.case,
            b.quantity,
            100.0 * e16,
            100.0 * e24
        );
        assert!(
            e24.abs() < tol,
            "{} {}: {:+.2} % at 24 intervals",
            b.case,
            b.quantity,
            100.0 * e24
        );
    }
}

#[test]
fn square_plate_frequencies_approach_the_ritz_values() {
    let opts = CaseOptions::new();
    // the measured errors at 24 intervals are at most 7.4 / 9.5 / 4.5 / 4.7 % (the sixth
    // mode, six intervals per half wave), at 48 within 2.7 %
    for (edges, tol) in [
        (PlateEdges::Ssss, 0.08),
        (PlateEdges::Cccc, 0.10),
        (PlateEdges::Cfff, 0.05),
        (PlateEdges::Ffff, 0.05),
    ] {
        let coarse = square_plate(edges, 16, &opts).unwrap();
        let fine = square_plate(edges, 24, &opts).unwrap();
        assert_eq!(fine.len(), 6, "{}", edges.name());
        approaches(&coarse, &fine, tol);
    }
}

#[test]
fn nafems_fv12_frequencies_approach_the_reference() {
    let opts = CaseOptions::new();
    let coarse = nafems_fv12(16, &opts).unwrap();
    let fine = nafems_fv12(24, &opts).unwrap();
    let finer = nafems_fv12(32, &opts).unwrap();
    let finest = nafems_fv12(48, &opts).unwrap();
    assert_eq!(fine.len(), 8);
    approaches(&coarse, &fine, 0.05);
    // the lowest three converge to NAFEMS: their Richardson limits from 24 / 32 / 48
    // intervals within 0.5 % (measured -0.12 / -0.12 / +0.13 %; at 24 intervals they read
    // -1.53 / -0.99 / -2.11 %, and 16 intervals are not yet in the asymptotic range)
    for ((a, b), c) in fine.iter().zip(&finer).zip(&finest).take(3) {
        let h = [1.0 / 24.0, 1.0 / 32.0, 1.0 / 48.0];
        let (limit, order) =
            shellsph_validation::richardson(h, [a.measured, b.measured, c.measured])
                .unwrap_or_else(|| panic!("{}: not monotone", c.quantity));
        let e = limit / c.reference - 1.0;
        assert!(
            e.abs() < 0.005 && order > 1.0,
            "{}: limit {:+.2} % (order {order:.2})",
            c.quantity,
            100.0 * e
        );
    }
}

#[test]
fn simply_supported_buckling_loads_approach_the_thin_plate_values() {
    // measured -2.85 % at 16 and -1.33 % at 24 intervals for both loadings (-0.38 % at 48)
    let opts = CaseOptions::new();
    for loading in [InPlane::Uniaxial, InPlane::Biaxial] {
        let coarse = plate_buckling(loading, 16, &opts).unwrap();
        let fine = plate_buckling(loading, 24, &opts).unwrap();
        approaches(&coarse, &fine, 0.015);
    }
}

#[test]
fn no_layout_has_a_spurious_low_mode() {
    // the clamped and the free plate on the five layouts at refinement 0.5 (20
    // intervals): a spurious low-energy mode of an irregular layout would take the place
    // of one of the generator's modes and read far below it. Measured against the
    // generator: the first mode within 1.89 %, the six within 10.01 % (the graded clamped
    // plate's fifth, whose coarse end has 1.5 times the mean spacing)
    let opts = CaseOptions::new();
    for edges in [PlateEdges::Cccc, PlateEdges::Ffff] {
        let layouts = plate_layouts(edges, 0.5, &opts).unwrap();
        let generator = &layouts[0].1;
        for (layout, rows) in &layouts {
            for (m, g) in rows.iter().zip(generator) {
                println!(
                    "{} {}: {:+.2} % (generator {:+.2} %), against the generator {:+.2} %",
                    edges.name(),
                    m.quantity,
                    100.0 * m.rel_error(),
                    100.0 * g.rel_error(),
                    100.0 * (m.measured / g.measured - 1.0)
                );
            }
            let against = |k: usize| rows[k].measured / generator[k].measured - 1.0;
            assert!(
                against(0).abs() < 0.03,
                "{} {}: first mode {:+.2} % from the generator's",
                edges.name(),
                layout.name(),
                100.0 * against(0)
            );
            for (k, m) in rows.iter().enumerate() {
                assert!(
                    against(k).abs() < 0.15,
                    "{} {}: {:+.2} % from the generator's",
                    edges.name(),
                    m.quantity,
                    100.0 * against(k)
                );
            }
        }
    }
}
