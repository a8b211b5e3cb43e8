//! Natural frequencies of square plates at the defaults (BENCHMARKS.md 1.5, NAFEMS FV12)
//! and the buckling loads of the simply supported one:
//! under refinement every mode comes nearer its reference, with no spurious mode among
//! the tabulated ones. The finer levels and the limits are in docs/validation.md
//! (`cargo run --release --example vibration`).

use shellsph_validation::CaseOptions;
use shellsph_validation::vibration::{
    InPlane, PlateEdges, nafems_fv12, plate_buckling, square_plate,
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
    assert_eq!(fine.len(), 8);
    approaches(&coarse, &fine, 0.05);
    // the lowest three (measured -1.54 / -1.42 / -1.66 % at 24 intervals) within 2 %
    for m in &fine[..3] {
        assert!(
            m.rel_error().abs() < 0.02,
            "{}: {:+.2} %",
            m.quantity,
            100.0 * m.rel_error()
        );
    }
}

#[test]
fn simply_supported_buckling_loads_approach_the_thin_plate_values() {
    // measured -2.64 % at 16 and -1.17 % at 24 intervals for both loadings (-0.29 % at 48)
    let opts = CaseOptions::new();
    for loading in [InPlane::Uniaxial, InPlane::Biaxial] {
        let coarse = plate_buckling(loading, 16, &opts).unwrap();
        let fine = plate_buckling(loading, 24, &opts).unwrap();
        approaches(&coarse, &fine, 0.015);
    }
}
