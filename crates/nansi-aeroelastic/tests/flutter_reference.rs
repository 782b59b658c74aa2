//! The sweep's eigenvalues against a stored reference computed by the straightforward
//! implementation (one frequency-domain solve per secant iterate, each mode on its own): the
//! optimisations of the sweep (shared set-up across modes, conjugate motions, accumulated wake
//! rows, reused loads) must give the same eigenvalues to 1e-10 relative about the flat Goland
//! wing. About the loaded states the bound is 1e-9: there the eigenvalues carry round-off
//! amplified to a few 1e-10 (with the landed Biot–Savart kernel, a change of α by 1e-13 of
//! itself moves the Goland wing's at 2° by up to 4.0e-10; the AVX-512 kernel, whose velocities
//! differ from it by round-off, moves them by up to 6.3e-10; the flat wing's are the same to
//! the bit with both kernels). `NANSI_BLESS=1` rewrites the reference from the code (only for
//! a deliberate change of the numbers).

mod common;
use common::*;
use nansi_aeroelastic::*;
use std::fmt::Write;

const REFERENCE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/data/flutter_reference.txt"
);

/// One line per tracked mode and speed: `case mode speed re im`, then one per crossing.
fn lines(case: &str, r: &FlutterResult) -> String {
    let mut out = String::new();
    for (j, m) in r.modes.iter().enumerate() {
        for (v, e) in r.speeds_m_s.iter().zip(&m.eigenvalue) {
            let [re, im] = e.expect("every speed converged");
            writeln!(out, "{case} mode{j} {v} {re:.17e} {im:.17e}").unwrap();
        }
    }
    for c in &r.crossings {
        writeln!(
            out,
            "{case} crossing{} {:?} {:.17e} {:.17e}",
            c.mode, c.kind, c.speed_m_s, c.frequency_rad_s
        )
        .unwrap();
    }
    out
}

fn cases() -> String {
    let mut out = String::new();
    // Goland about the undeformed state (zero circulation), bracketing its flutter speed.
    let mut goland_flat = goland(16, 8, 1);
    goland_flat.uvlm.density_kg_m3 = 1.02;
    let s = FlutterSettings {
        speeds_m_s: vec![150.0, 160.0, 170.0],
        ..Default::default()
    };
    out += &lines("goland-16x8", &flutter_sweep(&goland_flat, &s).unwrap());
    // Goland at 2°: loaded and deformed, steady circulation and wake terms in play.
    let mut goland_loaded = goland(8, 4, 1);
    goland_loaded.uvlm.density_kg_m3 = 1.02;
    let s = FlutterSettings {
        speeds_m_s: vec![150.0, 175.0],
        alpha_rad: 2f64.to_radians(),
        modes: 4,
        wake_chords: 10.0,
        ..Default::default()
    };
    out += &lines(
        "goland-8x4-2deg",
        &flutter_sweep(&goland_loaded, &s).unwrap(),
    );
    // HALE at 4° with gravity: large deformation, a new equilibrium at each speed.
    let s = FlutterSettings {
        speeds_m_s: vec![20.0, 25.0],
        alpha_rad: 4f64.to_radians(),
        modes: 4,
        wake_chords: 10.0,
        ..Default::default()
    };
    out += &lines(
        "hale-12x4-4deg",
        &flutter_sweep(&hale(8, 4, 4, 1, 1), &s).unwrap(),
    );
    // The shipped hale-flutter.toml's lattice (graded outer strips), three speeds of its sweep.
    let s = FlutterSettings {
        speeds_m_s: vec![11.0, 13.0, 15.0],
        ..s
    };
    out += &lines(
        "hale-graded-24x4-4deg",
        &flutter_sweep(&hale_graded(16, 8, 4, 1), &s).unwrap(),
    );
    out
}

#[test]
fn sweep_eigenvalues_equal_the_stored_reference() {
    let ours = cases();
    if std::env::var_os("NANSI_BLESS").is_some() {
        std::fs::write(REFERENCE, &ours).unwrap();
    }
    let stored = std::fs::read_to_string(REFERENCE).unwrap();
    let (a, b): (Vec<&str>, Vec<&str>) = (ours.lines().collect(), stored.lines().collect());
    assert_eq!(a.len(), b.len(), "ours:\n{ours}\nstored:\n{stored}");
    let mut worst = 0.0f64;
    for (x, y) in a.iter().zip(&b) {
        let (px, py): (Vec<&str>, Vec<&str>) = (x.split(' ').collect(), y.split(' ').collect());
        assert_eq!(px[..3], py[..3], "{x} against {y}");
        let num = |p: &[&str]| -> Vec<f64> { p[3..].iter().map(|v| v.parse().unwrap()).collect() };
        let (nx, ny) = (num(&px), num(&py));
        let size = ny.iter().map(|v| v * v).sum::<f64>().sqrt();
        let diff = nx
            .iter()
            .zip(&ny)
            .map(|(p, q)| (p - q).powi(2))
            .sum::<f64>()
            .sqrt();
        let e = diff / size;
        println!("{x}: {e:.1e}");
        worst = worst.max(e);
        let bound = if px[0] == "goland-16x8" { 1e-10 } else { 1e-9 };
        assert!(e <= bound, "{x} against {y}: {e:e} relative");
    }
    println!("largest relative difference {worst:.2e}");
}
