//! The typed case: TOML round trips, the field-path setter and getter, and parse errors that
//! name the key and its line.

use nansi::case::{GustShape, Scheme, StartFrom};
use nansi::Case;

#[test]
fn every_shipped_case_round_trips_through_toml_unchanged() {
    for (name, _, text) in nansi::examples::EXAMPLES {
        let case = Case::from_toml(text).unwrap();
        let again = Case::from_toml(&case.to_toml().unwrap()).unwrap();
        assert_eq!(case, again, "{name}");
    }
}

#[test]
fn set_changes_the_field_and_validates_like_the_file() {
    let mut case = Case::from_toml(nansi::examples::example("hale-gust").unwrap()).unwrap();
    case.set("flow.speed_m_s", 12.5).unwrap();
    assert_eq!(case.flow.as_ref().unwrap().speed_m_s, 12.5);
    case.set("gust.length_chords", 30.0).unwrap();
    assert_eq!(case.gust.as_ref().unwrap().length_chords, Some(30.0));
    case.set("gust.profile", "sharp-edged").unwrap();
    assert_eq!(case.gust.as_ref().unwrap().profile, GustShape::SharpEdged);
    case.set("coupling.scheme", "one-pass").unwrap();
    assert_eq!(case.coupling.scheme, Scheme::OnePass);
    case.set("beam.sections[0].ei2_n_m2", 2.0e4).unwrap();
    assert_eq!(
        case.beam.as_ref().unwrap().sections[0].ei2_n_m2,
        Some(2.0e4)
    );
    assert_eq!(
        case.get("flow.speed_m_s").unwrap(),
        Some(toml::Value::Float(12.5))
    );
    assert_eq!(case.get("motion.frequency_hz").unwrap(), None);

    // The same errors as a file with these values; the case is left as it was.
    let before = case.clone();
    let err =
        |case: &mut Case, path: &str, v: toml::Value| case.set(path, v).unwrap_err().to_string();
    let e = err(&mut case, "beam.sections[0].ei2_n_m2", (-1.0).into());
    assert!(e.starts_with("beam.sections[0].ei2_n_m2:"), "{e}");
    let e = err(&mut case, "flow.density_kg_m3", f64::NAN.into());
    assert!(e.starts_with("flow.density_kg_m3:"), "{e}");
    let e = err(&mut case, "coupling.start", "sideways".into());
    assert!(
        e.starts_with("coupling.start:") && e.contains("impulsive"),
        "{e}"
    );
    let e = err(&mut case, "flow.speed", 3.0.into());
    assert!(e.contains("speed"), "{e}");
    let e = err(&mut case, "flow.speed_m_s", "fast".into());
    assert!(e.starts_with("flow.speed_m_s:"), "{e}");
    let e = err(&mut case, "beam.sections[7].mu_kg_m", 1.0.into());
    assert!(e.starts_with("beam.sections[7].mu_kg_m:"), "{e}");
    assert_eq!(case, before);
}

#[test]
fn parse_errors_name_the_key_and_its_line() {
    let text = nansi::examples::example("hale").unwrap();
    let line = text
        .lines()
        .position(|l| l.starts_with("start = "))
        .unwrap()
        + 1;
    let bad = text.replace("start = \"impulsive\"", "start = \"sideways\"");
    let e = Case::from_toml(&bad).unwrap_err().to_string();
    assert!(e.starts_with("coupling.start: unknown variant"), "{e}");
    assert!(e.ends_with(&format!("(line {line})")), "{e}");
    let e = Case::from_toml(&text.replace("[flow]", "[flow]\nspeed = 3.0")).unwrap_err();
    assert!(
        e.to_string().contains("flow") && e.to_string().contains("speed"),
        "{e}"
    );
    let e = Case::from_toml(&format!(
        "{text}\n[[beam.point_masses]]\nat = \"middle\"\nmass_kg = 1.0\n"
    ))
    .unwrap_err()
    .to_string();
    assert!(e.contains("beam.point_masses") && e.contains("at"), "{e}");
    assert_eq!(
        Case::from_toml(text).unwrap().coupling.start,
        StartFrom::Impulsive
    );
}

/// docs/case-format.md lists the range of every number exactly as the code checks it
/// (`NANSI_BLESS=1` rewrites the table from the code).
#[test]
fn documented_ranges_are_the_code_s() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/case-format.md");
    let doc = std::fs::read_to_string(path).unwrap();
    let mut table = String::from("| key | min | max |\n|---|---|---|\n");
    for r in nansi::case::ranges::RANGES {
        table.push_str(&format!("| `{}` | {:e} | {:e} |\n", r.key, r.min, r.max));
    }
    let (begin, end) = ("<!-- ranges:begin -->\n", "<!-- ranges:end -->");
    let i = doc.find(begin).expect("ranges:begin marker") + begin.len();
    let j = doc.find(end).expect("ranges:end marker");
    if std::env::var_os("NANSI_BLESS").is_some() {
        std::fs::write(path, format!("{}{table}{}", &doc[..i], &doc[j..])).unwrap();
        return;
    }
    assert_eq!(
        &doc[i..j],
        table,
        "docs/case-format.md ranges differ from the code: rerun with NANSI_BLESS=1"
    );
}

/// Regression (fuzzing the Python layer): a table given as a list was read by position when it
/// came from a script (`flow = [20.0, 3.0]` became speed and angle), where the file form
/// refuses it; so was a fixed-size value from a longer list.
#[test]
fn a_table_given_as_a_list_is_refused_from_a_script_as_from_a_file() {
    let text = nansi::examples::example("rect-ar8").unwrap();
    let mut value: toml::Value = toml::from_str(text).unwrap();
    value["flow"] = toml::Value::try_from(vec![20.0, 3.0]).unwrap();
    let e = Case::from_value(value).unwrap_err().to_string();
    assert!(e.starts_with("flow") && e.contains("table"), "{e}");
    let mut case = Case::from_toml(text).unwrap();
    let e = case.set("flow", vec![20.0, 3.0]).unwrap_err().to_string();
    assert!(e.starts_with("flow") && e.contains("table"), "{e}");
    let e = case
        .set("aero.moment_point_m", vec![0.0, 0.0, 0.0, 1.0])
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("aero.moment_point_m"), "{e}");
    assert_eq!(
        case,
        Case::from_toml(text).unwrap(),
        "a failed set leaves the case"
    );
}

/// Regression (fuzzing the Python layer): a misspelt path read as an absent field, so
/// `case.get("flow.sped_m_s", 10.0)` returned the default; the setter named it.
#[test]
fn getting_a_field_that_does_not_exist_is_an_error_naming_it() {
    let case = Case::from_toml(nansi::examples::example("rect-ar8").unwrap()).unwrap();
    let e = case.get("flow.sped_m_s").unwrap_err().to_string();
    assert!(
        e.starts_with("flow.sped_m_s") && e.contains("speed_m_s"),
        "{e}"
    );
    // A field the case leaves out is absent, not an error.
    assert_eq!(case.get("gust").unwrap(), None);
    assert!(case.get("flow.density_kg_m3").unwrap().is_some());
}
