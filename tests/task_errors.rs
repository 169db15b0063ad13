//! Bad task files and bad flags (docs/design.md §10, §12): each error class gets one test that runs the
//! real binary, `comply sample <file> --samples 10 --backend cpu --report <dir>/R.json`, on
//! `tasks/block_tracking.toml` with one defect, and checks that it exits 2 with one `error: `
//! line on stderr naming the file, the line of the defect and the key, with no panic, nothing on
//! stdout and no report written.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_comply");
const BASE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tasks/block_tracking.toml");
const TASKS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tasks");

fn base() -> String {
    std::fs::read_to_string(BASE).expect("tasks/block_tracking.toml is readable")
}

/// The base text with the first `from` replaced by `to`; `from` must occur exactly once.
fn edit(from: &str, to: &str) -> String {
    edit_text(&base(), from, to)
}

fn edit_text(text: &str, from: &str, to: &str) -> String {
    assert_eq!(
        text.matches(from).count(),
        1,
        "`{from}` should occur exactly once in the text being edited"
    );
    text.replacen(from, to, 1)
}

/// The 1-based line of `needle` in `text`; `needle` must occur exactly once.
fn line_of(text: &str, needle: &str) -> usize {
    assert_eq!(
        text.matches(needle).count(),
        1,
        "`{needle}` should occur exactly once in:\n{text}"
    );
    let at = text.find(needle).unwrap();
    text[..at].matches('\n').count() + 1
}

fn sample(task: &Path, extra: &[&str]) -> Output {
    Command::new(BIN)
        .arg("sample")
        .arg(task)
        .args(["--samples", "10"])
        .args(extra)
        .stdin(Stdio::null())
        .output()
        .expect("the comply binary runs")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// Exit code 2, no panic, nothing on stdout, stderr exactly one line starting with `error: `;
/// returns that line.
fn assert_refused(out: &Output, what: &str) -> String {
    let stderr = text(&out.stderr);
    let stdout = text(&out.stdout);
    assert!(
        !stderr.contains("panicked") && !stdout.contains("panicked"),
        "{what}: the binary panicked:\n{stderr}"
    );
    assert_eq!(
        out.status.code(),
        Some(2),
        "{what}: expected exit code 2, got {:?}; stderr:\n{stderr}",
        out.status
    );
    assert_eq!(
        stdout, "",
        "{what}: expected nothing on stdout; stderr:\n{stderr}"
    );
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(
        lines.len(),
        1,
        "{what}: expected one line on stderr, got:\n{stderr}"
    );
    assert!(
        lines[0].starts_with("error: "),
        "{what}: stderr should start with `error: `, got:\n{stderr}"
    );
    lines[0].to_string()
}

/// Writes `contents` as `<name>.toml` into a fresh folder, runs `comply sample` on it with a
/// report in the same folder, and checks the refusal: the message starts
/// `error: <file>:<line>:` with `line` one of `lines`, and names each of `needles`. The folder
/// holds only the task file afterwards. Returns the message.
fn assert_bad_task(name: &str, contents: &str, lines: &[usize], needles: &[&str]) -> String {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(format!("{name}.toml"));
    std::fs::write(&path, contents).unwrap();
    let report = dir.path().join("R.json");
    let out = sample(
        &path,
        &["--backend", "cpu", "--report", report.to_str().unwrap()],
    );
    let message = assert_refused(&out, name);
    let located = lines
        .iter()
        .any(|l| message.starts_with(&format!("error: {}:{l}:", path.display())));
    assert!(
        located,
        "{name}: the message should start `error: {}:<line>:` with <line> in {lines:?}, got:\n{message}",
        path.display()
    );
    for needle in needles {
        assert!(
            message.contains(needle),
            "{name}: the message should name {needle}, got:\n{message}"
        );
    }
    assert!(!report.exists(), "{name}: a report was written");
    let left: Vec<PathBuf> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p != &path)
        .collect();
    assert!(left.is_empty(), "{name}: files left behind: {left:?}");
    message
}

/// `assert_bad_task` for a defect on a single line, found by `marker`.
fn assert_bad_at(name: &str, contents: &str, marker: &str, needles: &[&str]) -> String {
    let line = line_of(contents, marker);
    assert_bad_task(name, contents, &[line], needles)
}

// ---------------------------------------------------------------------------------------------
// The harness itself: the base file is good, so every refusal below is the defect's.

#[test]
fn base_file_samples_and_writes_a_report() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("good.toml");
    std::fs::write(&path, base()).unwrap();
    let report = dir.path().join("R.json");
    let out = sample(
        &path,
        &["--backend", "cpu", "--report", report.to_str().unwrap()],
    );
    assert_eq!(out.status.code(), Some(0), "stderr:\n{}", text(&out.stderr));
    assert!(report.exists(), "the report was not written");
}

#[test]
fn shipped_tasks_all_load() {
    let mut loaded = Vec::new();
    for entry in std::fs::read_dir(TASKS).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let task = comply::task::load(&path)
                .unwrap_or_else(|e| panic!("{} does not load: {e}", path.display()));
            assert!(
                task.goal.is_some(),
                "{}: the shipped tasks all have a goal",
                path.display()
            );
            loaded.push(path);
        }
    }
    assert!(
        loaded.len() >= 4,
        "expected the four shipped tasks, found {loaded:?}"
    );
}

// ---------------------------------------------------------------------------------------------
// TOML and schema errors.

#[test]
fn toml_syntax_error() {
    let t = edit("travel = 0.02", "travel = = 0.02");
    assert_bad_at("syntax", &t, "travel = = 0.02", &["motion"]);
    // An unclosed table header.
    let t = edit("[uncertainty]", "[uncertainty");
    assert_bad_at("syntax_header", &t, "[uncertainty", &["uncertainty"]);
    // An unterminated string.
    let t = edit("name = \"peg\"", "name = \"peg");
    assert_bad_at("syntax_string", &t, "name = \"peg", &[]);
}

#[test]
fn unknown_key_at_top_level() {
    let t = edit(
        "name = \"block-tracking\"",
        "name = \"block-tracking\"\ncolour = \"red\"",
    );
    assert_bad_at("unknown_top", &t, "colour", &["unknown key", "`colour`"]);
}

#[test]
fn unknown_key_in_a_table() {
    let t = edit("force = 0.5 ", "forse = 0.5 ");
    assert_bad_at(
        "unknown_table",
        &t,
        "forse",
        &["unknown key", "`forse`", "uncertainty"],
    );
    // In an array of tables.
    let t = edit(
        "pose = { position = [0.0, 0.0, -0.025] }",
        "pose = { position = [0.0, 0.0, -0.025] }\nmass = 2.0",
    );
    assert_bad_at(
        "unknown_fixed",
        &t,
        "mass",
        &["unknown key", "`mass`", "fixed"],
    );
    // In an inline table.
    let t = edit(
        "shape = { box = [0.030, 0.035, 0.100] }",
        "shape = { box = [0.030, 0.035, 0.100], colour = 1 }",
    );
    assert_bad_at(
        "unknown_inline",
        &t,
        "colour",
        &["unknown key", "`colour`", "moving"],
    );
}

#[test]
fn missing_key() {
    // `motion.travel`: reported at the `[motion]` header, the table that lacks it.
    let t = edit("travel = 0.02\n", "");
    assert_bad_at(
        "missing_travel",
        &t,
        "[motion]",
        &["missing key", "`travel`", "motion"],
    );
    // `moving.name`.
    let t = edit("name = \"peg\"\n", "");
    assert_bad_at(
        "missing_moving_name",
        &t,
        "[moving]",
        &["missing key", "`name`", "moving"],
    );
    // `fixed[0].name`.
    let t = edit("name = \"block\"\n", "");
    assert_bad_at(
        "missing_fixed_name",
        &t,
        "[[fixed]]",
        &["missing key", "`name`", "fixed"],
    );
    // A whole required table: there is no line for what is absent, so line 1.
    let t = edit(
        "[contact]\ntolerance = 0.0005    # m\napplied_force = 10.0  # N\nlength_scale = 0.05   # m\n",
        "",
    );
    assert_bad_task("missing_contact", &t, &[1], &["missing key", "`contact`"]);
}

/// A value of the wrong type is a schema error: it should name the key, not only its table.
#[test]
fn wrong_type_names_the_key() {
    let t = edit("travel = 0.02", "travel = \"far\"");
    assert_bad_at("wrong_type", &t, "travel = \"far\"", &["`motion.travel`"]);
}

/// A vector with two components should name the key.
#[test]
fn wrong_length_vector_names_the_key() {
    let t = edit("direction = [0.0, 0.0, -1.0]", "direction = [0.0, -1.0]");
    assert_bad_at(
        "wrong_length",
        &t,
        "direction = [0.0, -1.0]",
        &["`motion.direction`"],
    );
}

/// A key given twice should name the key.
#[test]
fn duplicate_key_names_the_key() {
    let t = edit("travel = 0.02", "travel = 0.02\ntravel = 0.03");
    assert_bad_at(
        "duplicate_key",
        &t,
        "travel = 0.03",
        &["duplicate key", "travel"],
    );
}

// ---------------------------------------------------------------------------------------------
// Numbers.

#[test]
fn nan_number() {
    let t = edit("travel = 0.02", "travel = nan");
    assert_bad_at(
        "nan",
        &t,
        "travel = nan",
        &["`motion.travel`", "finite", "NaN"],
    );
    // In a vector: the component is named.
    let t = edit(
        "direction = [0.0, 0.0, -1.0]",
        "direction = [nan, 0.0, -1.0]",
    );
    assert_bad_at(
        "nan_vector",
        &t,
        "[nan, 0.0, -1.0]",
        &["`motion.direction[0]`", "finite"],
    );
}

#[test]
fn inf_number() {
    let t = edit("position = 0.002", "position = inf");
    assert_bad_at(
        "inf",
        &t,
        "position = inf",
        &["`uncertainty.position`", "finite", "inf"],
    );
    let t = edit("force = 0.5 ", "force = +inf ");
    assert_bad_at("plus_inf", &t, "+inf", &["`uncertainty.force`", "finite"]);
    let t = edit("length_scale = 0.05", "length_scale = -inf");
    assert_bad_at(
        "minus_inf",
        &t,
        "-inf",
        &["`contact.length_scale`", "finite"],
    );
    let t = edit(
        "position = [0.0, 0.0, -0.025]",
        "position = [0.0, inf, -0.025]",
    );
    assert_bad_at(
        "inf_pose",
        &t,
        "[0.0, inf, -0.025]",
        &["`fixed[0].pose.position[1]`", "finite"],
    );
}

#[test]
fn negative_box_size() {
    let t = edit("[0.20, 0.20, 0.05]", "[0.20, -0.20, 0.05]");
    assert_bad_at(
        "negative_box",
        &t,
        "[0.20, -0.20, 0.05]",
        &["`fixed[0].shape.box[1]`", "-0.2"],
    );
}

#[test]
fn zero_box_size() {
    let t = edit("[0.030, 0.035, 0.100]", "[0.030, 0.035, 0.0]");
    assert_bad_at(
        "zero_box",
        &t,
        "[0.030, 0.035, 0.0]",
        &["`moving.shape.box[2]`", "> 0"],
    );
}

#[test]
fn zero_travel() {
    let t = edit("travel = 0.02", "travel = 0");
    assert_bad_at(
        "zero_travel",
        &t,
        "travel = 0",
        &["`motion.travel`", "> 0", "got 0"],
    );
}

#[test]
fn contact_tolerance_not_positive() {
    let t = edit("tolerance = 0.0005", "tolerance = 0.0");
    assert_bad_at(
        "zero_tolerance",
        &t,
        "tolerance = 0.0",
        &["`contact.tolerance`", "> 0"],
    );
    let t = edit("tolerance = 0.0005", "tolerance = -0.001");
    assert_bad_at(
        "negative_tolerance",
        &t,
        "tolerance = -0.001",
        &["`contact.tolerance`", "> 0", "-0.001"],
    );
}

#[test]
fn negative_uncertainty() {
    let t = edit("orientation = 0.05", "orientation = -0.05");
    assert_bad_at(
        "negative_orientation",
        &t,
        "orientation = -0.05",
        &["`uncertainty.orientation`", "-0.05"],
    );
    let t = edit("position = 0.002", "position = -0.002");
    assert_bad_at(
        "negative_position",
        &t,
        "position = -0.002",
        &["`uncertainty.position`", "-0.002"],
    );
}

#[test]
fn friction_negative_non_finite_or_huge() {
    let with = |mu: &str| {
        edit(
            "length_scale = 0.05",
            &format!("length_scale = 0.05\nfriction = {mu}"),
        )
    };
    let t = with("-0.3");
    assert_bad_at(
        "negative_friction",
        &t,
        "friction = -0.3",
        &["`contact.friction`", "-0.3"],
    );
    let t = with("nan");
    assert_bad_at(
        "nan_friction",
        &t,
        "friction = nan",
        &["`contact.friction`", "finite"],
    );
    let t = with("1e3");
    assert_bad_at(
        "huge_friction",
        &t,
        "friction = 1e3",
        &["`contact.friction`", "≤ 10"],
    );
    let t = with("\"high\"");
    assert_bad_at("text_friction", &t, "friction = \"high\"", &["friction"]);
}

#[test]
fn zero_direction_vector() {
    let t = edit(
        "direction = [0.0, 0.0, -1.0]",
        "direction = [0.0, 0.0, 0.0]",
    );
    assert_bad_at(
        "zero_direction",
        &t,
        "direction = [0.0, 0.0, 0.0]",
        &["`motion.direction`", "nonzero"],
    );
    let t = edit("track = [1.0, 0.0, 0.0]", "track = [0.0, 0.0, 0.0]");
    assert_bad_at(
        "zero_track",
        &t,
        "track = [0.0, 0.0, 0.0]",
        &["`goal.track`", "nonzero"],
    );
}

#[test]
fn sampling_seed_out_of_range() {
    let t = edit("seed = 1", "seed = -1");
    assert_bad_at("seed_negative", &t, "seed = -1", &["`sampling.seed`", "-1"]);
    let t = edit("seed = 1", "seed = 4294967296");
    assert_bad_at(
        "seed_too_big",
        &t,
        "seed = 4294967296",
        &["`sampling.seed`", "4294967296"],
    );
}

// ---------------------------------------------------------------------------------------------
// Goal labels.

#[test]
fn goal_label_names_no_feature() {
    let t = edit("peg:-x-z\"", "peg:-x-q\"");
    assert_bad_at(
        "no_feature",
        &t,
        "peg:-x-q",
        &["`goal.contacts[0]`", "`peg:-x-q`", "no feature"],
    );
}

#[test]
fn goal_label_names_no_part() {
    let t = edit("\"block:+z / peg:-x-z\"", "\"blok:+z / peg:-x-z\"");
    assert_bad_at(
        "no_part",
        &t,
        "blok:+z",
        &["`goal.contacts[0]`", "`blok:+z`", "no part"],
    );
}

#[test]
fn goal_label_malformed() {
    let t = edit("\"block:+z / peg:-x-z\"", "\"block:+z peg:-x-z\"");
    assert_bad_at(
        "malformed_label",
        &t,
        "block:+z peg:-x-z",
        &["`goal.contacts[0]`", "`block:+z peg:-x-z`"],
    );
    // `/` without the spaces around it, in a second contact.
    let t = edit(
        "\"block:+z / peg:-x-z\"",
        "\"block:+z / peg:-x-z\", \"block:+z/peg:-x+y-z\"",
    );
    assert_bad_at(
        "malformed_slash",
        &t,
        "block:+z/peg:-x+y-z",
        &["`goal.contacts[1]`"],
    );
}

#[test]
fn goal_label_wrong_kinds() {
    // Edge / face swapped: the face comes first.
    let t = edit("\"block:+z / peg:-x-z\"", "\"peg:-x-z / block:+z\"");
    let message = assert_bad_at(
        "swapped",
        &t,
        "peg:-x-z / block:+z",
        &["`goal.contacts[0]`", "a face before", "`peg:-x-z` is a"],
    );
    // The kind is spelled `Edge` today; either case is fine.
    assert!(
        message.to_lowercase().contains("is an edge"),
        "swapped: the message should say the feature is an edge, got:\n{message}"
    );
    // A face in an edge x edge contact.
    let t = edit("\"block:+z / peg:-x-z\"", "\"block:+z x peg:-x-z\"");
    assert_bad_at(
        "face_in_ee",
        &t,
        "block:+z x peg:-x-z",
        &["`goal.contacts[0]`", "edge"],
    );
    // Both features on the moving part.
    let t = edit("\"block:+z / peg:-x-z\"", "\"peg:+z / peg:-x-z\"");
    assert_bad_at(
        "same_side",
        &t,
        "peg:+z / peg:-x-z",
        &["`goal.contacts[0]`", "moving"],
    );
}

// ---------------------------------------------------------------------------------------------
// Parts.

#[test]
fn duplicate_part_names() {
    // A fixed part named like the moving part.
    let t = edit("name = \"block\"", "name = \"peg\"  # dup");
    assert_bad_at(
        "dup_moving",
        &t,
        "# dup",
        &["`fixed[0].name`", "`peg`", "twice"],
    );
    // Two fixed parts with one name: the second is named.
    let t = format!(
        "{}\n[[fixed]]\nname = \"block\"  # again\nshape = {{ box = [0.1, 0.1, 0.1] }}\n",
        base()
    );
    assert_bad_at(
        "dup_fixed",
        &t,
        "# again",
        &["`fixed[1].name`", "`block`", "twice"],
    );
    // Two pieces of one fixed part with one name.
    let t = edit(
        "shape = { box = [0.20, 0.20, 0.05] }",
        "pieces = [\n  { name = \"a\", shape = { box = [0.1, 0.1, 0.1] } },\n  \
         { name = \"a\", shape = { box = [0.2, 0.2, 0.2] } },\n]",
    );
    assert_bad_at(
        "dup_piece",
        &t,
        "[0.2, 0.2, 0.2]",
        &["`fixed[0].pieces[1].name`", "`a`", "twice"],
    );
}

#[test]
fn fixed_part_with_both_shape_and_pieces() {
    let pieces = "pieces = [ { name = \"a\", shape = { box = [0.1, 0.1, 0.1] } } ]";
    let t = edit(
        "shape = { box = [0.20, 0.20, 0.05] }",
        &format!("shape = {{ box = [0.20, 0.20, 0.05] }}\n{pieces}"),
    );
    // Any line of the part is a fair place: its header, its name (where the message is now),
    // its `shape` or its `pieces`.
    let lines = [
        line_of(&t, "[[fixed]]"),
        line_of(&t, "name = \"block\""),
        line_of(&t, "shape = { box = [0.20, 0.20, 0.05] }"),
        line_of(&t, pieces),
    ];
    assert_bad_task(
        "shape_and_pieces",
        &t,
        &lines,
        &["`fixed[0]", "`shape`", "`pieces`"],
    );
}

// ---------------------------------------------------------------------------------------------
// Files and flags.

#[test]
fn task_file_that_does_not_exist() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("no_such_task.toml");
    let report = dir.path().join("R.json");
    let out = sample(
        &path,
        &["--backend", "cpu", "--report", report.to_str().unwrap()],
    );
    let message = assert_refused(&out, "missing file");
    assert!(
        message.contains(&path.display().to_string()),
        "the message should name the file, got:\n{message}"
    );
    assert!(!report.exists(), "a report was written");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

#[test]
fn backend_gpu_refuses_a_task_it_cannot_take() {
    // The GPU table keeps at most 256 representatives per state: `keep = 300` is refused before
    // any work (and without an adapter, the missing adapter is refused the same way).
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("keep.toml");
    std::fs::write(&path, edit("keep = 64", "keep = 300")).unwrap();
    let report = dir.path().join("R.json");
    let out = sample(
        &path,
        &["--backend", "gpu", "--report", report.to_str().unwrap()],
    );
    let stderr = text(&out.stderr);
    // Mesa may print its own cosmetic `error: XDG_RUNTIME_DIR …` lines first.
    let message = stderr
        .lines()
        .find(|l| l.starts_with("error: --backend gpu"))
        .unwrap_or_else(|| panic!("no error line in:\n{stderr}"));
    assert_eq!(out.status.code(), Some(2), "stderr:\n{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(
        message.contains("--backend gpu")
            && (message.contains("keep") || message.contains("adapter")),
        "the message should say why `--backend gpu` is refused, got:\n{message}"
    );
    assert!(!report.exists(), "a report was written");
}

/// Runs `comply sample` with `--samples` far too many to finish in `limit`: a refusal that
/// comes within it came before sampling.
fn sample_refused_quickly(task: &Path, report: &Path, limit: Duration) -> Output {
    let mut child = Command::new(BIN)
        .arg("sample")
        .arg(task)
        .args(["--samples", "100000000000", "--backend", "cpu", "--report"])
        .arg(report)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the comply binary runs");
    let started = Instant::now();
    loop {
        if child.try_wait().unwrap().is_some() {
            return child.wait_with_output().unwrap();
        }
        if started.elapsed() > limit {
            let _ = child.kill();
            let out = child.wait_with_output().unwrap();
            panic!(
                "not refused within {limit:?}: it sampled before checking the report path; stderr:\n{}",
                text(&out.stderr)
            );
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[test]
fn unwritable_report_path_is_refused_before_sampling() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("good.toml");
    std::fs::write(&path, base()).unwrap();
    let report = dir.path().join("missing_folder").join("R.json");
    let out = sample_refused_quickly(&path, &report, Duration::from_secs(30));
    let message = assert_refused(&out, "report in a missing folder");
    assert!(
        message.contains(&report.display().to_string()),
        "the message should name the report path, got:\n{message}"
    );
    assert!(!report.exists());
    assert!(!report.parent().unwrap().exists(), "the folder was created");
    let left: Vec<PathBuf> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p != &path)
        .collect();
    assert!(left.is_empty(), "files left behind: {left:?}");
}

#[test]
fn report_path_that_is_a_folder_is_refused_before_sampling() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("good.toml");
    std::fs::write(&path, base()).unwrap();
    let folder = dir.path().join("out");
    std::fs::create_dir(&folder).unwrap();
    let out = sample_refused_quickly(&path, &folder, Duration::from_secs(30));
    let message = assert_refused(&out, "report path is a folder");
    assert!(
        message.contains(&folder.display().to_string()),
        "the message should name the report path, got:\n{message}"
    );
    assert_eq!(
        std::fs::read_dir(&folder).unwrap().count(),
        0,
        "something was written into the folder"
    );
}
