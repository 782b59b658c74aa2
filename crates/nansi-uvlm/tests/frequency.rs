//! The frequency-domain linearisation against central differences of the nonlinear solvers:
//! the steady solve for the geometric and surface-velocity parts (s = 0), and harmonic motion of
//! the time-domain solver with a prescribed wake for the unsteady part (wake, dΓ/dt), on a
//! twisted, cambered, randomly deformed half wing at 5° (Γ₀ ≠ 0, so every term is active).

mod common;
use common::Lcg;
use common::*;
use faer::c64;
use nansi_uvlm::frequency::C3;
use nansi_uvlm::*;

const NC: usize = 4;
const NS: usize = 6;
const ROWS: usize = 40;
const U: f64 = 10.0;
const CHORD: f64 = 1.0;

impl Lcg {
    /// `n` random vectors; those of the root nodes (spanwise index 0, on the symmetry plane)
    /// stay in the plane.
    fn vectors(&mut self, n: usize, scale: f64) -> Vec<[f64; 3]> {
        (0..n)
            .map(|q| {
                let y = if q % (NS + 1) == 0 { 0.0 } else { 1.0 };
                [
                    self.next() * scale,
                    y * self.next() * scale,
                    self.next() * scale,
                ]
            })
            .collect()
    }
}

/// The test lattice on `nodes`: its strips graded toward the tip ([`setup`]), so the control
/// points sit off the strips' middles (Spacing::control_fraction).
fn graded(nodes: Vec<[f64; 3]>) -> Lattice {
    Lattice::from_nodes(NC, NS, nodes)
        .and_then(|l| l.with_control_fractions(Spacing::CosineOuter.control_fractions(NS)))
        .unwrap()
}

fn setup() -> (Lattice, UvlmParams, [f64; 3], f64) {
    let mut wing = WingGeometry::rectangular_half(3.0, CHORD, NC, NS);
    wing.spanwise_spacing = Spacing::CosineOuter;
    wing.stations[1].twist_rad = (-3f64).to_radians();
    wing.stations[1].leading_edge_m[0] = 0.3;
    wing.camber = Camber::Naca4 {
        max_camber: 0.04,
        max_camber_position: 0.4,
    };
    let base = Lattice::from_geometry(&wing).unwrap();
    // A non-planar "deformed" shape: random node offsets of 1 % chord, root row kept on y = 0.
    let mut rng = Lcg(7);
    let d = rng.vectors(base.nodes().len(), 0.01 * CHORD);
    let nodes: Vec<[f64; 3]> = base
        .nodes()
        .iter()
        .zip(&d)
        .map(|(p, d)| [p[0] + d[0], p[1] + d[1], p[2] + d[2]])
        .collect();
    let lattice = graded(nodes);
    let params = UvlmParams {
        density_kg_m3: 1.2,
        symmetry: true,
        wake_model: WakeModel::Prescribed,
        max_wake_rows: ROWS,
        ..Default::default()
    };
    let fs = Freestream::from_alpha(U, 5f64.to_radians())
        .unwrap()
        .velocity_m_s;
    (lattice, params, fs, CHORD / NC as f64 / U)
}

fn real(v: &[[f64; 3]]) -> Vec<C3> {
    v.iter().map(|p| p.map(|x| c64::new(x, 0.0))).collect()
}

fn rel_err(ours: &[C3], reference: &[[f64; 3]], imag: Option<&[[f64; 3]]>) -> f64 {
    let (mut e, mut n) = (0.0, 0.0);
    for (k, (o, r)) in ours.iter().zip(reference).enumerate() {
        for c in 0..3 {
            let refc = c64::new(r[c], imag.map_or(0.0, |i| i[k][c]));
            e += (o[c] - refc).norm_sqr();
            n += refc.norm_sqr();
        }
    }
    (e / n).sqrt()
}

/// Steady loads of the nonlinear solver on `nodes` with node velocities `vel`, wake as long as
/// the linearisation's.
fn steady(
    params: &UvlmParams,
    fs: [f64; 3],
    dt: f64,
    nodes: &[[f64; 3]],
    vel: &[[f64; 3]],
) -> Vec<[f64; 3]> {
    let mut u = Uvlm::new(graded(nodes.to_vec()), *params).unwrap();
    u.set_surface(nodes, vel, GeometryChange::Deformed).unwrap();
    let flow = Freestream { velocity_m_s: fs };
    u.solve_steady(0.0, &flow, ROWS as f64 * U * dt)
        .unwrap()
        .panel_force_n
        .clone()
}

#[test]
fn steady_state_equals_the_nonlinear_steady_solve() {
    let (lattice, params, fs, dt) = setup();
    let lin = FrequencyUvlm::new(&lattice, &params, fs, dt, ROWS).unwrap();
    let zero = vec![[0.0; 3]; lattice.nodes().len()];
    let f = steady(&params, fs, dt, lattice.nodes(), &zero);
    let e = rel_err(&real(lin.steady_forces()), &f, None);
    println!("steady forces: relative difference {e:.2e}");
    assert!(e < 1e-10, "{e}");
}

#[test]
fn static_linearisation_equals_central_differences() {
    let (lattice, params, fs, dt) = setup();
    let lin = FrequencyUvlm::new(&lattice, &params, fs, dt, ROWS).unwrap();
    let n = lattice.nodes().len();
    let mut rng = Lcg(11);
    let dx = rng.vectors(n, 1.0);
    let dv = rng.vectors(n, 1.0);
    let zero = vec![[0.0; 3]; n];
    let eps = 1e-5;
    let shifted = |s: f64| -> Vec<[f64; 3]> {
        lattice
            .nodes()
            .iter()
            .zip(&dx)
            .map(|(p, d)| [p[0] + s * d[0], p[1] + s * d[1], p[2] + s * d[2]])
            .collect()
    };
    let scaled = |s: f64| -> Vec<[f64; 3]> { dv.iter().map(|d| d.map(|x| s * x)).collect() };
    let cd = |fp: Vec<[f64; 3]>, fm: Vec<[f64; 3]>, h: f64| -> Vec<[f64; 3]> {
        fp.iter()
            .zip(&fm)
            .map(|(a, b)| std::array::from_fn(|c| (a[c] - b[c]) / (2.0 * h)))
            .collect()
    };
    // Geometry at rest (normals, control points, segments, the wake following the trailing edge).
    let fd_x = cd(
        steady(&params, fs, dt, &shifted(eps), &zero),
        steady(&params, fs, dt, &shifted(-eps), &zero),
        eps,
    );
    // Surface velocity at fixed geometry (linear in the velocities: any step).
    let fd_v = cd(
        steady(&params, fs, dt, lattice.nodes(), &scaled(1e-3)),
        steady(&params, fs, dt, lattice.nodes(), &scaled(-1e-3)),
        1e-3,
    );
    let zc = real(&zero);
    let out = lin
        .panel_forces(
            c64::new(0.0, 0.0),
            &[
                SurfaceMotion {
                    displacement: real(&dx),
                    velocity: zc.clone(),
                },
                SurfaceMotion {
                    displacement: zc,
                    velocity: real(&dv),
                },
            ],
        )
        .unwrap();
    let (ex, ev) = (rel_err(&out[0], &fd_x, None), rel_err(&out[1], &fd_v, None));
    println!("s = 0: geometry {ex:.2e}, surface velocity {ev:.2e} relative to central differences");
    report(
        "Frequency-domain UVLM at s = 0, deformed cambered half wing at 5°: geometry and surface-velocity parts",
        "central differences of the nonlinear steady solve",
        &format!("{ex:.1e} / {ev:.1e} relative"),
        "< 1e-6",
        "static_linearisation_equals_central_differences",
    );
    assert!(ex < 1e-6 && ev < 1e-6, "{ex} {ev}");
}

#[test]
fn harmonic_response_equals_the_time_domain_solver() {
    let (lattice, params, fs, dt) = setup();
    let lin = FrequencyUvlm::new(&lattice, &params, fs, dt, ROWS).unwrap();
    let n = lattice.nodes().len();
    let mut rng = Lcg(5);
    let dxr = rng.vectors(n, 1.0);
    let dxi = rng.vectors(n, 1.0);
    let dvr = rng.vectors(n, U);
    let dvi = rng.vectors(n, U);
    let cplx = |a: &[[f64; 3]], b: &[[f64; 3]]| -> Vec<C3> {
        a.iter()
            .zip(b)
            .map(|(x, y)| std::array::from_fn(|c| c64::new(x[c], y[c])))
            .collect()
    };
    let period = 20;
    let omega = 2.0 * std::f64::consts::PI / (period as f64 * dt);
    let lin_f = lin
        .panel_forces(
            c64::new(0.0, omega),
            &[SurfaceMotion {
                displacement: cplx(&dxr, &dxi),
                velocity: cplx(&dvr, &dvi),
            }],
        )
        .unwrap()
        .remove(0);
    // Time domain: settle at rest (the start-up wake leaves the kept rows), then move
    // harmonically, x = x₀ + ε Re(δx e^{iωt}), for several periods.
    let flow = Freestream { velocity_m_s: fs };
    let (settle, periods) = (4 * ROWS, 8);
    let run = |eps: f64| -> Vec<Vec<[f64; 3]>> {
        let mut u = Uvlm::new(lattice.clone(), params).unwrap();
        u.solve_steady(0.0, &flow, ROWS as f64 * U * dt).unwrap();
        let mut out = Vec::new();
        for k in 0..settle + periods * period {
            let t = k as f64 * dt;
            if k >= settle {
                let ph = omega * (k - settle) as f64 * dt;
                let (c, s) = (ph.cos(), ph.sin());
                let nodes: Vec<[f64; 3]> = (0..n)
                    .map(|q| {
                        std::array::from_fn(|d| {
                            lattice.nodes()[q][d] + eps * (dxr[q][d] * c - dxi[q][d] * s)
                        })
                    })
                    .collect();
                let vel: Vec<[f64; 3]> = (0..n)
                    .map(|q| std::array::from_fn(|d| eps * (dvr[q][d] * c - dvi[q][d] * s)))
                    .collect();
                u.set_surface(&nodes, &vel, GeometryChange::Deformed)
                    .unwrap();
            }
            let l = u.step(t, dt, &flow).unwrap();
            if k >= settle + (periods - 1) * period {
                out.push(l.panel_force_n.clone());
            }
        }
        out
    };
    let eps = 1e-5;
    let (fp, fm) = (run(eps), run(-eps));
    // Harmonic amplitude over the last period: (2/N) Σ δF_n e^{−iωt_n}.
    let m = NC * NS;
    let mut fit = vec![[c64::new(0.0, 0.0); 3]; m];
    for (q, (a, b)) in fp.iter().zip(&fm).enumerate() {
        let ph = omega * ((periods - 1) * period + q) as f64 * dt;
        let e = c64::new(ph.cos(), -ph.sin()) * (2.0 / period as f64);
        for k in 0..m {
            for c in 0..3 {
                fit[k][c] += e * ((a[k][c] - b[k][c]) / (2.0 * eps));
            }
        }
    }
    let re: Vec<[f64; 3]> = fit.iter().map(|v| v.map(|x| x.re)).collect();
    let im: Vec<[f64; 3]> = fit.iter().map(|v| v.map(|x| x.im)).collect();
    let e = rel_err(&lin_f, &re, Some(&im));
    println!(
        "harmonic motion, ωΔt = {:.3}: relative difference {e:.2e}",
        omega * dt
    );
    report(
        "Frequency-domain UVLM, harmonic motion (k = ωc/2U = 0.63) of a deformed cambered half wing at 5°",
        "central differences of the time-domain solver (prescribed wake), last of 8 periods",
        &format!("{e:.1e} relative"),
        "< 1e-6",
        "harmonic_response_equals_the_time_domain_solver",
    );
    assert!(e < 1e-6, "{e}");
}
