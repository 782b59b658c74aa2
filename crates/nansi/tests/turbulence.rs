//! `[turbulence]` through the case: keys, defaults and errors, the field sized to the run, the
//! turbulence on the surface and on the wake, and the statistics of a run.

use nansi::analysis::run::{run, Frame, RunObserver, Silent, StepInfo};
use nansi::analysis::statistics::turbulence_statistics;
use nansi::analysis::History;
use nansi::uvlm::{Component, SpectrumModel, TurbulenceSpec};
use nansi::Case;

/// A small rigid wing (AR 4, 4 x 8 panels, prescribed wake) for 48 steps of a quarter chord,
/// in vertical turbulence only.
const RIGID: &str = r#"
[aero]
span_m = 4.0
chord_m = 1.0
chordwise_panels = 4
spanwise_panels = 8

[flow]
speed_m_s = 10.0
alpha_deg = 4.0

[wake]
model = "prescribed"
max_rows = 40

[dynamics]
dt_chords = 0.25
steps = 48

[turbulence]
seed = 3
sigma_m_s = [0.0, 0.0, 0.5]
length_m = [20.0, 20.0, 20.0]
"#;

fn err_field(case: &mut Case, key: &str, value: toml::Value) -> String {
    match case.set(key, value) {
        Ok(()) => panic!("{key} accepted"),
        Err(e) => e.field().unwrap_or("").to_string(),
    }
}

/// The shipped example's σ and L are the MIL-F-8785C medium/high-altitude model for moderate
/// turbulence at 30 000 ft written out: Figure 7, linear between 2.7 ft/s at 25 000 ft and
/// 0.4 ft/s at 35 000 ft, σ = 1.55 ft/s = 0.4724 m/s, L = 2500 ft (MIL-F-8785C §3.7.2.3).
#[test]
fn example_turbulence_is_the_mil_spec_moderate_model_at_30000_ft() {
    let case = Case::from_toml(nansi::examples::example("hale-turbulence").unwrap()).unwrap();
    let t = case.turbulence.clone().unwrap();
    let explicit = t.params().unwrap();
    let from_severity = TurbulenceSpec {
        sigma_m_s: None,
        length_m: None,
        severity: Some(nansi::uvlm::Severity::Moderate),
        altitude_m: Some(30_000.0 * 0.3048),
        ..t
    }
    .params()
    .unwrap();
    assert_eq!(explicit.model, SpectrumModel::VonKarman);
    for c in 0..3 {
        assert!((explicit.sigma_m_s[c] - from_severity.sigma_m_s[c]).abs() < 5e-4);
        assert!((explicit.length_m[c] - from_severity.length_m[c]).abs() < 1e-9);
    }
    assert!((from_severity.sigma_m_s[2] - 1.55 * 0.3048).abs() < 1e-12);
}

#[test]
fn turbulence_keys_are_set_got_and_checked_naming_the_key() {
    let mut case = Case::from_toml(RIGID).unwrap();
    case.validate().unwrap();
    assert_eq!(
        case.get("turbulence.sigma_m_s[2]").unwrap(),
        Some(toml::Value::Float(0.5))
    );
    case.set("turbulence.seed", 11).unwrap();
    assert_eq!(case.turbulence.as_ref().unwrap().seed, 11);
    case.set("turbulence.model", "dryden").unwrap();
    assert_eq!(
        case.turbulence.as_ref().unwrap().model,
        SpectrumModel::Dryden
    );
    case.set("turbulence.spanwise_points", 5).unwrap();
    let bad = [
        ("turbulence.sigma_m_s[2]", toml::Value::Float(-1.0)),
        ("turbulence.length_m[0]", toml::Value::Float(0.0)),
        ("turbulence.dx_m", toml::Value::Float(f64::NAN)),
        ("turbulence.spanwise_points", toml::Value::Integer(0)),
        ("turbulence.altitude_m", toml::Value::Float(3.0e4)),
        ("turbulence.field_length_m", toml::Value::Float(-5.0)),
    ];
    for (key, v) in bad {
        assert_eq!(err_field(&mut case, key, v), key);
    }
    // All three intensities zero: the table names the vector.
    let mut zero = Case::from_toml(&RIGID.replace("[0.0, 0.0, 0.5]", "[0.0, 0.0, 0.0]")).unwrap();
    assert_eq!(
        zero.validate().unwrap_err().field(),
        Some("turbulence.sigma_m_s")
    );
    zero.set("turbulence.sigma_m_s", vec![0.2, 0.2, 0.2])
        .unwrap();
    // Without σ, the MIL defaults need a severity and an altitude; at 20 km moderate has none.
    let no_sigma = RIGID.replace("sigma_m_s = [0.0, 0.0, 0.5]\n", "");
    let e = Case::from_toml(&no_sigma).unwrap().validate().unwrap_err();
    assert_eq!(e.field(), Some("turbulence.sigma_m_s"), "{e}");
    let high = no_sigma.replace(
        "seed = 3",
        "seed = 3\nseverity = \"moderate\"\naltitude_m = 20000.0",
    );
    let e = Case::from_toml(&high).unwrap().validate().unwrap_err();
    assert_eq!(e.field(), Some("turbulence.severity"), "{e}");
    let severe = high.replace("\"moderate\"", "\"severe\"");
    Case::from_toml(&severe).unwrap().validate().unwrap();
    // A structure has nothing for turbulence to act on.
    let beam = nansi::examples::example("goland-beam").unwrap().to_string()
        + "\n[turbulence]\nseed = 1\nsigma_m_s = [1.0, 1.0, 1.0]\nlength_m = [100.0, 100.0, 100.0]\n";
    let e = Case::from_toml(&beam).unwrap().validate().unwrap_err();
    assert_eq!(e.field(), Some("turbulence"), "{e}");
    // Unknown keys and bad choices name the key at parse time.
    let typo = RIGID.replace("seed = 3", "seed = 3\nsigma = 1.0");
    let e = Case::from_toml(&typo).unwrap_err().to_string();
    assert!(e.starts_with("turbulence"), "{e}");
    let choice = RIGID.replace("seed = 3", "seed = 3\nmodel = \"kolmogorov\"");
    let e = Case::from_toml(&choice).unwrap_err().to_string();
    assert!(e.starts_with("turbulence.model"), "{e}");
}

/// Keeps the wake nodes of the last step.
#[derive(Default)]
struct LastWake(Vec<[f64; 3]>);

impl RunObserver for LastWake {
    fn start(&mut self, _columns: &[String]) -> nansi::Result<()> {
        Ok(())
    }
    fn record(&mut self, _info: &StepInfo, _row: &[f64], frame: &Frame<'_>) -> nansi::Result<()> {
        if let Frame::RigidWing { uvlm, .. } = frame {
            self.0 = uvlm.wake().nodes().to_vec();
        }
        Ok(())
    }
}

/// A prescribed wake moves with the flow field only, and the wing does not move: calm, every
/// wake node stays in its plane of shedding; in vertical turbulence the nodes move up and down
/// with it, by up to about σ_w × (the time since they were shed). So the turbulence reaches
/// the wake, not only the surface. The same seed gives the same history; another seed another.
#[test]
fn turbulence_acts_on_surface_and_wake_and_is_reproducible() {
    let case = Case::from_toml(RIGID).unwrap();
    let mut calm = case.clone();
    calm.turbulence = None;
    let (mut a, mut b) = (LastWake::default(), LastWake::default());
    let with = run(&case, &mut a).unwrap();
    let without = run(&calm, &mut b).unwrap();
    assert!(without.turbulence.is_none());
    let dz: f64 =
        a.0.iter()
            .zip(&b.0)
            .map(|(p, q)| (p[2] - q[2]).abs())
            .fold(0.0, f64::max);
    let t_end = 48.0 * 0.025;
    assert!(dz > 1e-3 && dz < 4.0 * 0.5 * t_end, "wake moved by {dz} m");
    let cl = |h: &History| h.column("CL").unwrap();
    let (c1, c0) = (cl(&with.history), cl(&without.history));
    assert!(c1.iter().zip(&c0).any(|(x, y)| (x - y).abs() > 1e-3));
    assert_eq!(run(&case, &mut Silent).unwrap().history, with.history);
    let mut other = case.clone();
    other.set("turbulence.seed", 4).unwrap();
    assert_ne!(run(&other, &mut Silent).unwrap().history, with.history);
}

/// The field covers the run: along the flow at least the distance flown, the wake and the
/// chord (here 8 L = 160 m is longer), across the span the wing with its margins; the
/// statistics list every history column but the time and the gust at the origin.
#[test]
fn field_covers_the_run_and_every_channel_gets_statistics() {
    let mut case = Case::from_toml(RIGID).unwrap();
    case.set("turbulence.length_m", vec![1.0, 1.0, 1.0])
        .unwrap();
    let r = run(&case, &mut Silent).unwrap();
    let s = r.turbulence.unwrap();
    let flown = 10.0 * 0.025 * (48.0 + 40.0) + 1.0;
    assert!(s.field_nx as f64 * s.field_dx_m >= flown);
    assert!((s.field_dx_m - 0.25).abs() < 1e-12);
    assert!(s.field_y_range_m[0] <= -2.0 - 1.0 && s.field_y_range_m[1] >= 2.0 + 1.0);
    let names: Vec<&str> = s.channels.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(
        names,
        ["CL", "CDi", "CM", "lift_N", "drag_N", "Fx_N", "Fy_N", "Fz_N"]
    );
    assert_eq!(s.input.len(), 1);
    assert_eq!(s.input[0].component, Component::W);
    assert_eq!(s.samples, r.history.rows.len());
}

/// Regressions (fuzzing): a scale far below the field's sample spacing (dx 0.25 m here) kept a
/// small part of the intensity, silently; and `nansi run --json` left out the statistics that
/// summary.json has (both now come from one function).
#[test]
fn an_unresolved_scale_is_warned_and_the_summary_carries_the_statistics() {
    let mut case = Case::from_toml(RIGID).unwrap();
    case.set("turbulence.length_m", vec![0.01, 0.01, 0.01])
        .unwrap();
    let r = run(&case, &mut Silent).unwrap();
    let unresolved: Vec<String> = r
        .warnings
        .iter()
        .filter(|w| matches!(w, nansi::Warning::TurbulenceUnresolved { .. }))
        .map(|w| w.to_string())
        .collect();
    assert_eq!(unresolved.len(), 1, "{:?}", r.warnings);
    assert!(unresolved[0].starts_with("turbulence w"), "{unresolved:?}");
    let json = nansi::report::run_summary_json(&r);
    assert!(json["turbulence"]["channels"].is_array(), "{json}");
    case.set("turbulence.length_m", vec![1.0, 1.0, 1.0])
        .unwrap();
    let r = run(&case, &mut Silent).unwrap();
    assert!(!r
        .warnings
        .iter()
        .any(|w| matches!(w, nansi::Warning::TurbulenceUnresolved { .. })));
}

/// On a synthetic record whose statistics are known: a mean plus a sine of amplitude A on a
/// whole number of periods has RMS A/√2 about the mean and peak ±A; the Welch PSD's integral
/// is the variance (Parseval, to the leakage of the Hann window at the record's ends: 2 %) and
/// its peak lies in the bin of the sine's frequency. Only the channels are checked here.
#[test]
fn statistics_of_a_known_record() {
    let (dt, n, f0, a, mean) = (0.01, 4000, 2.5, 3.0, 10.0);
    let history = History {
        columns: ["t_s", "lift_N", "subiterations"]
            .map(String::from)
            .to_vec(),
        rows: (0..n)
            .map(|k| {
                let t = (k + 1) as f64 * dt;
                vec![t, mean + a * (std::f64::consts::TAU * f0 * t).sin(), 3.0]
            })
            .collect(),
    };
    let spec = TurbulenceSpec {
        model: SpectrumModel::VonKarman,
        seed: 1,
        severity: None,
        altitude_m: None,
        sigma_m_s: Some([0.0, 0.0, 1.0]),
        length_m: Some([50.0; 3]),
        dx_m: None,
        field_length_m: None,
        spanwise_points: Some(1),
    };
    let field = spec.field(10.0, dt, 400.0, [0.0, 0.0]).unwrap();
    let s = turbulence_statistics(&history, dt, &field, [0.0; 3], 0.0).unwrap();
    assert_eq!(s.channels.len(), 1);
    let c = &s.channels[0];
    assert_eq!(c.name, "lift_N");
    assert!((c.mean - mean).abs() < 1e-9);
    assert!((c.rms - a / 2f64.sqrt()).abs() < 1e-9);
    assert!((c.peak.abs() - a).abs() < 1e-3);
    let df = s.frequency_hz[1] - s.frequency_hz[0];
    let variance: f64 = c.psd.iter().sum::<f64>() * df;
    assert!((variance / (a * a / 2.0) - 1.0).abs() < 0.02, "{variance}");
    let k = c
        .psd
        .iter()
        .enumerate()
        .fold(0, |b, (k, p)| if *p > c.psd[b] { k } else { b });
    assert!((s.frequency_hz[k] - f0).abs() <= df);
    // The input: the field at the point over exactly one period of the field (4000 samples
    // 0.1 m apart), whose variance is the sum of the spectrum over the field's frequencies
    // (Parseval; Veers' amplitudes are deterministic): Σ Φ(k ΔΩ) ΔΩ, ΔΩ = 2π / 400 m.
    let d_omega = std::f64::consts::TAU / (field.grid().nx as f64 * field.grid().dx_m);
    let discrete: f64 = (1..field.grid().nx / 2)
        .map(|k| field.params().spatial_psd(Component::W, k as f64 * d_omega) * d_omega)
        .sum();
    assert_eq!(field.grid().nx, n);
    let ratio = s.input[0].rms_m_s.powi(2) / discrete;
    assert!((ratio - 1.0).abs() < 1e-9, "{ratio}");
    assert_eq!(s.input[0].theory.len(), s.frequency_hz.len());
}

/// A gust in turbulence: the two velocities are summed. The wing is linear in small inputs, so
/// the CL increments of gust alone and turbulence alone add up to the increment of both, to
/// the lattice's small nonlinearity (the prescribed wake's shape changes with each: measured
/// 1.2e-3 of the largest increment, 0.69 in CL; the gust alone gives 0.10, so a
/// gust or a turbulence left out breaks the 1 % tolerance).
#[test]
fn gust_and_turbulence_are_summed() {
    let gust = "\n[gust]\nprofile = \"one-minus-cosine\"\namplitude_m_s = 0.3\nlength_m = 4.0\nx0_m = -1.0\n";
    let both = Case::from_toml(&(RIGID.to_string() + gust)).unwrap();
    let mut gust_only = both.clone();
    gust_only.turbulence = None;
    let mut turbulence_only = both.clone();
    turbulence_only.gust = None;
    let mut calm = gust_only.clone();
    calm.gust = None;
    let cl = |c: &Case| run(c, &mut Silent).unwrap().history.column("CL").unwrap();
    let (b, g, t, c) = (cl(&both), cl(&gust_only), cl(&turbulence_only), cl(&calm));
    let scale = b
        .iter()
        .zip(&c)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    assert!(scale > 1e-3);
    for k in 0..b.len() {
        let sum = (g[k] - c[k]) + (t[k] - c[k]);
        assert!(
            ((b[k] - c[k]) - sum).abs() < 0.01 * scale,
            "step {k}: both {} against the sum {sum}",
            b[k] - c[k]
        );
    }
}
