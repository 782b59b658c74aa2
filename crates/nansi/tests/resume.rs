//! Checkpoint and resume of `nansi run` at the library level: a run stopped at a checkpoint
//! and continued from its bytes gives the history and final state of the run that went
//! straight through, bit for bit, in each family; and the thread count changes nothing.

use nansi::analysis::run::{self, Frame, RunObserver, RunResult, Silent, StepInfo};
use nansi::checkpoint::Checkpoint;
use nansi::Case;

/// Keeps the bytes of the checkpoint taken after step `at`.
struct SaveAt {
    at: usize,
    bytes: Option<Vec<u8>>,
}

impl RunObserver for SaveAt {
    fn start(&mut self, _columns: &[String]) -> nansi::Result<()> {
        Ok(())
    }
    fn record(&mut self, _info: &StepInfo, _row: &[f64], _frame: &Frame<'_>) -> nansi::Result<()> {
        Ok(())
    }
    fn checkpoint_due(&mut self, info: &StepInfo) -> bool {
        info.step == self.at
    }
    fn save_checkpoint(&mut self, checkpoint: &mut Checkpoint) -> nansi::Result<()> {
        assert_eq!(checkpoint.step, self.at);
        self.bytes = Some(checkpoint.to_bytes()?);
        Ok(())
    }
}

fn example(name: &str, edits: &[(&str, toml::Value)]) -> Case {
    let mut case = Case::from_toml(nansi::examples::example(name).unwrap()).unwrap();
    for (path, value) in edits {
        case.set(path, value.clone()).unwrap();
    }
    case
}

/// The HALE wing of the shipped example, coarse enough to run in a second: 6 elements,
/// 2 chordwise panels (U dt one panel), free wake, 24 steps.
fn small_hale() -> Case {
    use toml::Value::{Float, Integer};
    example(
        "hale",
        &[
            ("beam.segments[0].elements", Integer(4)),
            ("beam.segments[1].elements", Integer(2)),
            ("aero.chordwise_panels", Integer(2)),
            ("wake.max_rows", Integer(16)),
            ("dynamics.dt_s", Float(0.1)),
            ("dynamics.t_end_s", Float(2.4)),
        ],
    )
}

fn bits(r: &RunResult) -> (Vec<Vec<u64>>, String) {
    let rows = r
        .history
        .rows
        .iter()
        .map(|row| row.iter().map(|v| v.to_bits()).collect())
        .collect();
    // Debug prints every float in shortest round-trip form (-0.0 included): equal text is
    // equal bits.
    (rows, format!("{:?}", r.final_beam.as_ref().map(|b| &b.1)))
}

/// Stops a run at `at` (through a checkpoint written to bytes), resumes it, and compares.
fn resumed_equals_straight(case: &Case, at: usize) {
    let mut saver = SaveAt { at, bytes: None };
    let straight = run::run(case, &mut saver).unwrap();
    assert!(straight.stop.completed, "{:?}", straight.stop);
    let checkpoint = Checkpoint::from_bytes(&saver.bytes.expect("a checkpoint at `at`")).unwrap();
    let resumed = run::resume(case, &checkpoint, &mut Silent).unwrap();
    assert!(resumed.stop.completed, "{:?}", resumed.stop);
    assert_eq!(straight.history.rows.len(), resumed.history.rows.len());
    assert!(
        bits(&straight) == bits(&resumed),
        "{}: resumed run differs",
        case.case.name
    );
    assert_eq!(
        straight.summary.steps_completed(),
        resumed.summary.steps_completed()
    );
}

#[test]
fn structure_resumes_bitwise() {
    use toml::Value::Float;
    let case = example(
        "hale-beam",
        &[
            ("dynamics.t_end_s", Float(0.5)),
            ("dynamics.dt_s", Float(0.01)),
        ],
    );
    resumed_equals_straight(&case, 17);
}

#[test]
fn rigid_wing_with_free_wake_resumes_bitwise() {
    let case = example("rect-ar8", &[("dynamics.steps", toml::Value::Integer(40))]);
    let (_, steps) = case.time_steps().unwrap();
    assert!(steps > 10);
    resumed_equals_straight(&case, steps / 2);
}

#[test]
fn coupled_wing_with_free_wake_resumes_bitwise() {
    resumed_equals_straight(&small_hale(), 9);
}

/// With 4 free rows the rows behind drift in the wake's frame (a uniform freestream), and the
/// tree code keeps their trees in blocks across steps: the frame is part of the checkpoint
/// (without it the resumed run would start a new frame, a rounding apart).
#[test]
fn a_wake_drifting_in_its_frame_resumes_bitwise() {
    let mut case = small_hale();
    case.set("wake.free_rows", toml::Value::Integer(4)).unwrap();
    case.set("wake.induction", "tree").unwrap();
    resumed_equals_straight(&case, 9);
}

#[test]
fn coupled_wing_from_trim_resumes_bitwise() {
    let mut case = small_hale();
    case.set("coupling.start", "trim").unwrap();
    resumed_equals_straight(&case, 5);
}

#[test]
fn another_case_or_a_corrupt_checkpoint_is_refused() {
    let case = small_hale();
    let mut saver = SaveAt { at: 3, bytes: None };
    run::run(&case, &mut saver).unwrap();
    let bytes = saver.bytes.unwrap();
    let checkpoint = Checkpoint::from_bytes(&bytes).unwrap();
    let mut other = case.clone();
    other.set("flow.alpha_deg", 4.0).unwrap();
    let e = run::resume(&other, &checkpoint, &mut Silent)
        .err()
        .expect("another case is refused")
        .to_string();
    assert!(e.contains("another case"), "{e}");
    let mut torn = bytes.clone();
    let k = torn.len() / 2;
    torn[k] ^= 1;
    let e = Checkpoint::from_bytes(&torn).unwrap_err().to_string();
    assert!(e.contains("corrupt"), "{e}");
    let e = Checkpoint::from_bytes(&bytes[..bytes.len() - 1])
        .unwrap_err()
        .to_string();
    assert!(e.contains("corrupt"), "{e}");
}

/// Regression (fuzzing): a data file the case reads, edited between a run's interruption and
/// its resume, was not noticed, and the history spliced the old gust's steps to the new one's.
#[test]
fn a_data_file_changed_since_the_checkpoint_is_refused() {
    let dir = std::env::temp_dir().join(format!("nansi-resume-gust-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("g.csv"), "t,w\n0,0\n0.5,1\n1,0\n").unwrap();
    let text = small_hale().to_toml().unwrap()
        + "\n[gust]\nprofile = \"tabulated\"\nfile = \"g.csv\"\nabscissa = \"time\"\n";
    let mut case = Case::from_toml(&text).unwrap();
    case.base_dir = dir.clone();
    let mut saver = SaveAt { at: 3, bytes: None };
    run::run(&case, &mut saver).unwrap();
    let checkpoint = Checkpoint::from_bytes(&saver.bytes.unwrap()).unwrap();
    std::fs::write(dir.join("g.csv"), "t,w\n0,0\n0.5,2\n1,0\n").unwrap();
    let e = run::resume(&case, &checkpoint, &mut Silent)
        .err()
        .expect("a changed gust file is refused")
        .to_string();
    assert!(e.contains("data file"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn one_and_two_threads_give_the_same_history() {
    let case = small_hale();
    let on = |n| {
        nansi::analysis::with_threads(Some(n), || run::run(&case, &mut Silent).unwrap()).unwrap()
    };
    assert!(bits(&on(1)) == bits(&on(2)));
}
