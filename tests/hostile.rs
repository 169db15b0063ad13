//! The hostile-input suite: the binary run on several hundred generated bad inputs — every
//! numeric task key at 0, −1, NaN, ±inf, 1e308 and 1e-300; every file argument as a missing
//! file, a folder, an empty file, a truncated file, `/dev/zero`, a FIFO, a symbolic-link loop and
//! a 1 GB sparse file; every output as a device, an input, another output, a name too long and a
//! path in a read-only folder. For each case it asserts what README's "What comply promises"
//! says: exit 2 with one line on stderr under 300 characters naming the key or the file (or exit
//! 0 where the input is legal), no panic, done in under 10 s with a peak resident size under
//! 500 MB, and no file left behind, changed or removed.
//!
//! `cargo test --release --test hostile -- --nocapture` prints the suite's counts.
#![cfg(unix)]

use std::collections::BTreeMap;
use std::ffi::CString;
use std::os::unix::ffi::OsStrExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::Mutex;
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_comply");
/// A case slower than this fails.
const TIME_LIMIT: Duration = Duration::from_secs(10);
/// A case still running after this is killed (a hang), so the suite itself cannot hang.
const KILL_AFTER: Duration = Duration::from_secs(30);
/// A case whose peak resident set is larger than this fails (kB, as `ru_maxrss` counts).
const MEMORY_LIMIT_KB: i64 = 500 * 1024;
/// The longest error line (characters).
const LINE_LIMIT: usize = 300;

/// What a case must do.
#[derive(Clone, Debug)]
enum Expect {
    /// Exit 0, writing every path in `writes`.
    Ok,
    /// Exit 2 with one line naming one of these.
    Refused(Vec<String>),
    /// A legal value that may still make a task no sample can use (every sample missing, say):
    /// exit 0, or exit 2 naming one of these.
    OkOrRefused(Vec<String>),
}

/// One run of the binary, in a folder of its own.
struct Case {
    name: String,
    /// Arguments; `@` at the start of one is replaced by the case's folder.
    args: Vec<String>,
    /// Files the case's folder holds before the run: name → bytes.
    files: Vec<(String, Vec<u8>)>,
    /// Special files to make in the case's folder.
    specials: Vec<(String, Special)>,
    /// Paths (relative to the folder) an `Ok` run writes.
    writes: Vec<String>,
    expect: Expect,
}

#[derive(Clone, Copy, Debug)]
enum Special {
    Folder,
    Fifo,
    /// A link to itself.
    LinkLoop,
    /// A link to `/dev/zero`.
    LinkToZero,
    /// A 1 GiB file with no data.
    Sparse,
    /// A folder that cannot be written (mode 0555).
    ReadOnlyFolder,
}

impl Case {
    fn new(name: impl Into<String>, args: &[&str], expect: Expect) -> Self {
        Case {
            name: name.into(),
            args: args.iter().map(|a| a.to_string()).collect(),
            files: Vec::new(),
            specials: Vec::new(),
            writes: Vec::new(),
            expect,
        }
    }
    fn file(mut self, name: &str, bytes: &[u8]) -> Self {
        self.files.push((name.to_string(), bytes.to_vec()));
        self
    }
    fn special(mut self, name: &str, kind: Special) -> Self {
        self.specials.push((name.to_string(), kind));
        self
    }
    fn writes(mut self, names: &[&str]) -> Self {
        self.writes.extend(names.iter().map(|n| n.to_string()));
        self
    }
}

fn refused(needles: &[&str]) -> Expect {
    Expect::Refused(needles.iter().map(|n| n.to_string()).collect())
}

fn ok_or_refused(needles: &[&str]) -> Expect {
    Expect::OkOrRefused(needles.iter().map(|n| n.to_string()).collect())
}

fn is_root() -> bool {
    // SAFETY: geteuid has no preconditions.
    unsafe { libc::geteuid() == 0 }
}

/// The files a run of the suite builds once and cases copy: a small task, its report, map and
/// graph, and a shard report.
struct Fixtures {
    task: Vec<u8>,
    mesh_task: Vec<u8>,
    mesh: Vec<u8>,
    report: Vec<u8>,
    sample_report: Vec<u8>,
    map: Vec<u8>,
    dot: Vec<u8>,
}

const TASK: &str = r#"name = "hostile"
[moving]
name = "peg"
shape = { box = [0.030, 0.035, 0.100] }
pose = { position = [0.0, 0.0, 0.0552] }
[[fixed]]
name = "block"
shape = { box = [0.20, 0.20, 0.05] }
pose = { position = [0.0, 0.0, -0.025] }
[motion]
direction = [0.0, 0.0, -1.0]
travel = 0.02
[uncertainty]
position = 0.002
orientation = 0.05
velocity = 0.05
force = 0.5
[contact]
tolerance = 0.0005
applied_force = 10.0
length_scale = 0.05
[goal]
contacts = ["block:+z / peg:-x-y-z", "block:+z / peg:-x+y-z"]
track = [1.0, 0.0, 0.0]
[sampling]
samples = 2000
seed = 1
keep = 8
"#;

impl Fixtures {
    fn make() -> Self {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        std::fs::write(d.join("task.toml"), TASK).unwrap();
        let ran = |args: &[&str]| {
            let o = Command::new(BIN)
                .args(args)
                .current_dir(d)
                .stdin(Stdio::null())
                .output()
                .unwrap();
            assert!(o.status.success(), "fixture {args:?}: {o:?}");
        };
        ran(&[
            "build",
            "task.toml",
            "--backend",
            "cpu",
            "--out",
            "map.cmap",
            "--report",
            "report.json",
            "--dot",
            "graph.dot",
        ]);
        ran(&[
            "sample",
            "task.toml",
            "--backend",
            "cpu",
            "--shard",
            "0/1",
            "--report",
            "sample.json",
        ]);
        let read = |n: &str| std::fs::read(d.join(n)).unwrap();
        let parts = Path::new(env!("CARGO_MANIFEST_DIR")).join("tasks/parts");
        Fixtures {
            task: TASK.as_bytes().to_vec(),
            mesh_task: TASK
                .replace(
                    r#"shape = { box = [0.20, 0.20, 0.05] }"#,
                    r#"shape = { mesh = "block.stl", units = "mm" }"#,
                )
                .into_bytes(),
            mesh: std::fs::read(parts.join("block.stl")).unwrap(),
            report: read("report.json"),
            sample_report: read("sample.json"),
            map: read("map.cmap"),
            dot: read("graph.dot"),
        }
    }
}

/// A numeric key of the task file, where it is written, and its legal range.
struct Key {
    /// As errors name it (`fixed[0].shape.box[1]`).
    name: String,
    /// The key without its index, which an error about the whole vector names.
    base: &'static str,
    /// The text in `TASK` that is replaced (empty for `[sim]` keys, which are appended)…
    original: String,
    /// …by this, with `{}` where the value goes.
    template: String,
    /// The legal range: lo, whether lo is excluded, hi.
    range: (f64, bool, f64),
    integer: bool,
    /// Keys a legal value may still be refused by (a pose that makes every sample miss).
    consequences: &'static [&'static str],
}

type Range = (f64, bool, f64);

const M: f64 = 1e6;

/// A scalar key of `TASK`, written `short = value` there.
fn scalar(
    name: &'static str,
    value: &str,
    range: Range,
    consequences: &'static [&'static str],
) -> Key {
    let short = name.rsplit('.').next().unwrap();
    Key {
        name: name.to_string(),
        base: name,
        original: format!("{short} = {value}"),
        template: format!("{short} = {{}}"),
        range,
        integer: false,
        consequences,
    }
}

/// The three components of a vector key of `TASK`, written `prefix[a, b, c]` there.
fn vector(
    base: &'static str,
    prefix: &str,
    values: [&str; 3],
    range: Range,
    consequences: &'static [&'static str],
) -> Vec<Key> {
    (0..3)
        .map(|i| {
            let mut parts = values.map(str::to_string);
            parts[i] = "{}".to_string();
            Key {
                name: format!("{base}[{i}]"),
                base,
                original: format!("{prefix}[{}]", values.join(", ")),
                template: format!("{prefix}[{}]", parts.join(", ")),
                range,
                integer: false,
                consequences,
            }
        })
        .collect()
}

/// A `[sim]` key, appended to the task as a table of its own.
fn sim(name: &'static str, range: Range, consequences: &'static [&'static str]) -> Key {
    let short = name.trim_start_matches("sim.");
    Key {
        name: name.to_string(),
        base: name,
        original: String::new(),
        template: format!("[sim]\n{short} = {{}}\n"),
        range,
        integer: false,
        consequences,
    }
}

/// Every numeric key (the vectors' components), with its range as README states it.
fn keys() -> Vec<Key> {
    let pose: &[&str] = &["moving.pose", "motion.travel"];
    let mut keys = Vec::new();
    keys.extend(vector(
        "moving.shape.box",
        "shape = { box = ",
        ["0.030", "0.035", "0.100"],
        (0.0, true, M),
        &["moving.shape.box"],
    ));
    keys.extend(vector(
        "moving.pose.position",
        "pose = { position = ",
        ["0.0", "0.0", "0.0552"],
        (-M, false, M),
        pose,
    ));
    keys.extend(vector(
        "fixed[0].shape.box",
        "shape = { box = ",
        ["0.20", "0.20", "0.05"],
        (0.0, true, M),
        &["fixed[0].shape.box"],
    ));
    keys.extend(vector(
        "fixed[0].pose.position",
        "pose = { position = ",
        ["0.0", "0.0", "-0.025"],
        (-M, false, M),
        pose,
    ));
    keys.extend(vector(
        "motion.direction",
        "direction = ",
        ["0.0", "0.0", "-1.0"],
        (-M, false, M),
        &["motion.direction", "moving.pose", "motion.travel"],
    ));
    keys.extend(vector(
        "goal.track",
        "track = ",
        ["1.0", "0.0", "0.0"],
        (-M, false, M),
        &["goal.track"],
    ));
    keys.extend([
        scalar("motion.travel", "0.02", (0.0, true, M), &["motion.travel"]),
        scalar("uncertainty.position", "0.002", (0.0, false, M), &[]),
        scalar(
            "uncertainty.orientation",
            "0.05",
            (0.0, false, std::f64::consts::PI),
            &[],
        ),
        scalar(
            "uncertainty.velocity",
            "0.05",
            (0.0, false, std::f64::consts::FRAC_PI_2),
            &[],
        ),
        // At 0 the map's cell size has no default.
        scalar(
            "uncertainty.force",
            "0.5",
            (0.0, false, M),
            &["uncertainty.force"],
        ),
        scalar(
            "contact.tolerance",
            "0.0005",
            (1e-9, false, M),
            &["contact.tolerance"],
        ),
        scalar("contact.applied_force", "10.0", (0.0, true, M), &[]),
        scalar("contact.length_scale", "0.05", (1e-6, false, M), &[]),
    ]);
    for (name, value, hi) in [
        ("sampling.samples", "2000", 9.2e18),
        ("sampling.seed", "1", u32::MAX as f64),
        ("sampling.keep", "8", 4096.0),
    ] {
        let lo = if name == "sampling.seed" { 0.0 } else { 1.0 };
        keys.push(Key {
            integer: true,
            ..scalar(name, value, (lo, false, hi), &[])
        });
    }
    keys.extend([
        sim("sim.spiral_pitch", (0.0, true, M), &[]),
        sim("sim.spiral_speed", (0.0, true, M), &[]),
        sim("sim.drop", (0.0, true, M), &[]),
        sim(
            "sim.tilt_angle",
            (0.0, true, std::f64::consts::FRAC_PI_4),
            &[],
        ),
        // A period above the time limit runs no period; one below 2e-5 s runs more than 10⁶.
        sim(
            "sim.period",
            (0.0, true, M),
            &["sim.period", "sim.time_limit"],
        ),
        sim("sim.speed", (0.0, true, M), &[]),
        sim("sim.f_ref", (0.0, true, M), &[]),
        sim("sim.k_f", (0.0, false, M), &[]),
        sim("sim.max_force", (0.0, true, M), &[]),
        sim(
            "sim.time_limit",
            (0.0, true, M),
            &["sim.time_limit", "sim.period"],
        ),
    ]);
    keys.push(Key {
        name: "build.rollouts".to_string(),
        base: "build.rollouts",
        original: String::new(),
        template: "[build]\nrollouts = {}\n".to_string(),
        range: (0.0, false, 1024.0),
        integer: true,
        consequences: &[],
    });
    keys.push(Key {
        name: "build.rollout_states".to_string(),
        base: "build.rollout_states",
        original: String::new(),
        template: "[build]\nrollout_states = {}\n".to_string(),
        range: (1.0, false, 65536.0),
        integer: true,
        consequences: &[],
    });
    let stiffness = ["2000.0", "2000.0", "2000.0", "20.0", "20.0", "20.0"];
    for i in 0..6 {
        let mut k = stiffness.map(str::to_string);
        k[i] = "{}".to_string();
        keys.push(Key {
            name: format!("sim.stiffness[{i}]"),
            base: "sim.stiffness",
            template: format!("[sim]\nstiffness = [{}]\n", k.join(", ")),
            ..sim("sim.stiffness", (0.0, true, 1e9), &[])
        });
    }
    keys
}

/// The task text with `key` set to `value`.
fn with_value(key: &Key, value: &str) -> String {
    let setting = key.template.replace("{}", value);
    if key.original.is_empty() {
        return format!("{TASK}{setting}");
    }
    let at: Vec<usize> = TASK
        .match_indices(&key.original)
        .map(|(at, _)| at)
        .collect();
    assert_eq!(at.len(), 1, "`{}` is in the task once", key.original);
    format!(
        "{}{setting}{}",
        &TASK[..at[0]],
        &TASK[at[0] + key.original.len()..]
    )
}

/// The numeric cases: every key × every hostile value.
fn numeric_cases() -> Vec<Case> {
    const VALUES: [(&str, f64); 7] = [
        ("0", 0.0),
        ("-1", -1.0),
        ("nan", f64::NAN),
        ("inf", f64::INFINITY),
        ("-inf", f64::NEG_INFINITY),
        ("1e308", 1e308),
        ("1e-300", 1e-300),
    ];
    let mut cases = Vec::new();
    for key in keys() {
        for (text, x) in VALUES {
            let (lo, open, hi) = key.range;
            let written_as_float = text.contains(['.', 'e', 'n', 'i']);
            let legal = x.is_finite()
                && (if open { x > lo } else { x >= lo })
                && x <= hi
                && !(key.integer && written_as_float);
            let mut needles = vec![key.name.as_str(), key.base];
            needles.extend(key.consequences);
            let expect = if !legal {
                refused(&needles)
            } else if key.consequences.is_empty() {
                Expect::Ok
            } else {
                ok_or_refused(&needles)
            };
            let task = with_value(&key, text);
            let case = if key.original.is_empty() {
                Case::new(
                    format!("{} = {text}", key.name),
                    &[
                        "simulate",
                        "@/task.toml",
                        "--no-map",
                        "--trials",
                        "3",
                        "--report",
                        "@/sim.json",
                    ],
                    expect,
                )
                .writes(&["sim.json"])
            } else {
                Case::new(
                    format!("{} = {text}", key.name),
                    &[
                        "build",
                        "@/task.toml",
                        "--samples",
                        "2000",
                        "--backend",
                        "cpu",
                        "--out",
                        "@/map.cmap",
                        "--report",
                        "@/report.json",
                    ],
                    expect,
                )
                .writes(&["map.cmap", "report.json"])
            };
            cases.push(case.file("task.toml", task.as_bytes()));
        }
    }
    cases
}

/// One file argument of one command: the command with `{}` where the hostile file goes, the
/// file's name (its extension matters), the valid contents it stands for, and the other files
/// the command needs.
struct FileArg {
    what: &'static str,
    args: Vec<&'static str>,
    name: &'static str,
    valid: Vec<u8>,
    others: Vec<(&'static str, Vec<u8>)>,
}

fn file_args(f: &Fixtures) -> Vec<FileArg> {
    let task = || ("task.toml", f.task.clone());
    vec![
        FileArg {
            what: "sample's task",
            args: vec![
                "sample",
                "{}",
                "--samples",
                "500",
                "--backend",
                "cpu",
                "--report",
                "@/out.json",
            ],
            name: "in.toml",
            valid: f.task.clone(),
            others: vec![],
        },
        FileArg {
            what: "build's task",
            args: vec![
                "build",
                "{}",
                "--samples",
                "500",
                "--backend",
                "cpu",
                "--out",
                "@/out.cmap",
            ],
            name: "in.toml",
            valid: f.task.clone(),
            others: vec![],
        },
        FileArg {
            what: "build's --from-report",
            args: vec![
                "build",
                "@/task.toml",
                "--from-report",
                "{}",
                "--out",
                "@/out.cmap",
            ],
            name: "in.json",
            valid: f.sample_report.clone(),
            others: vec![task()],
        },
        FileArg {
            what: "simulate's task",
            args: vec!["simulate", "{}", "--no-map", "--trials", "2"],
            name: "in.toml",
            valid: f.task.clone(),
            others: vec![],
        },
        FileArg {
            what: "simulate's --map",
            args: vec!["simulate", "@/task.toml", "--map", "{}", "--trials", "2"],
            name: "in.cmap",
            valid: f.map.clone(),
            others: vec![task()],
        },
        FileArg {
            what: "query's map",
            args: vec!["query", "{}", "--wrench", "0,0,9.32,0,0.126,0"],
            name: "in.cmap",
            valid: f.map.clone(),
            others: vec![],
        },
        FileArg {
            what: "inspect's map",
            args: vec!["inspect", "{}"],
            name: "in.cmap",
            valid: f.map.clone(),
            others: vec![],
        },
        FileArg {
            what: "merge's report",
            args: vec!["merge", "{}", "--out", "@/out.json"],
            name: "in.json",
            valid: f.sample_report.clone(),
            others: vec![],
        },
        FileArg {
            what: "plot's report",
            args: vec!["plot", "{}", "--out", "@/out.svg"],
            name: "in.json",
            valid: f.report.clone(),
            others: vec![],
        },
        FileArg {
            what: "plot's --dot",
            args: vec!["plot", "@/report.json", "--dot", "{}", "--out", "@/out.svg"],
            name: "in.dot",
            valid: f.dot.clone(),
            others: vec![("report.json", f.report.clone())],
        },
        FileArg {
            what: "bench's task",
            args: vec!["bench", "{}", "--samples", "500", "--backend", "cpu"],
            name: "in.toml",
            valid: f.task.clone(),
            others: vec![],
        },
        FileArg {
            what: "a task's mesh",
            args: vec![
                "sample",
                "@/task.toml",
                "--samples",
                "500",
                "--backend",
                "cpu",
            ],
            name: "block.stl",
            valid: f.mesh.clone(),
            others: vec![("task.toml", f.mesh_task.clone())],
        },
    ]
}

/// What stands where a file argument's file should be.
enum Bad {
    Missing,
    Special(Special),
    Bytes(Vec<u8>),
}

/// Every file argument × missing, folder, empty, truncated, `/dev/zero`, FIFO, link loop and
/// 1 GB sparse file.
fn file_cases(f: &Fixtures) -> Vec<Case> {
    let mut cases = Vec::new();
    for arg in file_args(f) {
        let half = arg.valid[..arg.valid.len() / 2].to_vec();
        let kinds = [
            ("missing", Bad::Missing),
            ("a folder", Bad::Special(Special::Folder)),
            ("empty", Bad::Bytes(Vec::new())),
            ("truncated", Bad::Bytes(half)),
            ("/dev/zero", Bad::Special(Special::LinkToZero)),
            ("a FIFO", Bad::Special(Special::Fifo)),
            ("a link loop", Bad::Special(Special::LinkLoop)),
            ("a 1 GB sparse file", Bad::Special(Special::Sparse)),
        ];
        for (kind, bad) in kinds {
            let in_path = format!("@/{}", arg.name);
            let args: Vec<String> = arg
                .args
                .iter()
                .map(|a| {
                    if *a == "{}" {
                        in_path.clone()
                    } else {
                        a.to_string()
                    }
                })
                .collect();
            let args: Vec<&str> = args.iter().map(String::as_str).collect();
            // comply does not parse DOT: a damaged graph is Graphviz's to refuse, and without
            // Graphviz the figure is drawn without it.
            let damaged_graph = arg.name.ends_with(".dot") && matches!(kind, "empty" | "truncated");
            let expect = if damaged_graph {
                ok_or_refused(&[arg.name])
            } else {
                refused(&[arg.name])
            };
            let mut case = Case::new(format!("{} {kind}", arg.what), &args, expect);
            if damaged_graph {
                case = case.writes(&["out.svg"]);
            }
            for (name, b) in &arg.others {
                case = case.file(name, b);
            }
            match bad {
                Bad::Missing => {}
                Bad::Special(s) => case = case.special(arg.name, s),
                Bad::Bytes(b) => case = case.file(arg.name, &b),
            }
            cases.push(case);
        }
    }
    cases
}

/// One output flag: the command with `{}` where the output goes, the output's name, the other
/// outputs it writes (relative names), and the inputs it reads (name → bytes).
struct OutputArg {
    what: &'static str,
    args: Vec<&'static str>,
    name: &'static str,
    other_outputs: Vec<&'static str>,
    inputs: Vec<(&'static str, Vec<u8>)>,
}

fn output_args(f: &Fixtures) -> Vec<OutputArg> {
    let task = || ("task.toml", f.task.clone());
    // A command of several outputs with `flag`'s output at `{}` and the others at their names.
    let several = |command: &[&'static str],
                   outputs: [(&'static str, &'static str); 3],
                   flag: &'static str,
                   name: &'static str| {
        let mut args = command.to_vec();
        let mut others = Vec::new();
        for (fl, n) in outputs {
            args.push(fl);
            if fl == flag {
                args.push("{}");
            } else {
                args.push(Box::leak(format!("@/{n}").into_boxed_str()));
                others.push(n);
            }
        }
        OutputArg {
            what: Box::leak(format!("{} {flag}", command[0]).into_boxed_str()),
            args,
            name,
            other_outputs: others,
            inputs: vec![task()],
        }
    };
    let build_command = [
        "build",
        "@/task.toml",
        "--samples",
        "500",
        "--backend",
        "cpu",
    ];
    let build_outputs = [
        ("--out", "m.cmap"),
        ("--report", "r.json"),
        ("--dot", "g.dot"),
    ];
    let build = |flag, name| several(&build_command, build_outputs, flag, name);
    let simulate_command = ["simulate", "@/task.toml", "--no-map", "--trials", "2"];
    let simulate_outputs = [
        ("--report", "s.json"),
        ("--trace", "t.csv"),
        ("--plot", "p.svg"),
    ];
    let simulate = |flag, name| several(&simulate_command, simulate_outputs, flag, name);
    vec![
        OutputArg {
            what: "sample --report",
            args: vec![
                "sample",
                "@/task.toml",
                "--samples",
                "500",
                "--backend",
                "cpu",
                "--report",
                "{}",
            ],
            name: "out.json",
            other_outputs: vec![],
            inputs: vec![task()],
        },
        build("--out", "out.cmap"),
        build("--report", "out.json"),
        build("--dot", "out.dot"),
        simulate("--report", "out.json"),
        simulate("--trace", "out.csv"),
        simulate("--plot", "out.svg"),
        OutputArg {
            what: "merge --out",
            args: vec!["merge", "@/sample.json", "--out", "{}"],
            name: "out.json",
            other_outputs: vec![],
            inputs: vec![("sample.json", f.sample_report.clone())],
        },
        OutputArg {
            what: "plot --out",
            args: vec!["plot", "@/report.json", "--out", "{}"],
            name: "out.svg",
            other_outputs: vec![],
            inputs: vec![("report.json", f.report.clone())],
        },
    ]
}

/// Every output × `/dev/full`, `/dev/null`, an input, another output, a name too long and a
/// read-only folder.
fn output_cases(f: &Fixtures) -> Vec<Case> {
    let mut cases = Vec::new();
    let long = format!("{}.json", "n".repeat(260));
    for out in output_args(f) {
        let input = out.inputs[0].0;
        let mut targets: Vec<(String, String, Expect, Vec<String>)> = vec![
            (
                "/dev/full".into(),
                "/dev/full".into(),
                refused(&["/dev/full"]),
                vec![],
            ),
            // A figure's format is its extension's, which `/dev/null` has not.
            if out.name.ends_with(".svg") {
                (
                    "/dev/null".into(),
                    "/dev/null".into(),
                    refused(&["/dev/null"]),
                    vec![],
                )
            } else {
                ("/dev/null".into(), "/dev/null".into(), Expect::Ok, vec![])
            },
            (
                "an input".into(),
                format!("@/{input}"),
                refused(&[input]),
                vec![],
            ),
            (
                "a name too long".into(),
                format!("@/{long}"),
                refused(&["nnnnnnnnnn.json"]),
                vec![],
            ),
        ];
        // Root writes a mode-0555 folder anyway: there the write is legal.
        let read_only = if is_root() {
            Expect::Ok
        } else {
            refused(&["locked"])
        };
        let ro_writes = if is_root() {
            vec![format!("locked/{}", out.name)]
        } else {
            vec![]
        };
        targets.push((
            "a read-only folder".into(),
            format!("@/locked/{}", out.name),
            read_only,
            ro_writes,
        ));
        if let Some(other) = out.other_outputs.first() {
            targets.push((
                "another output".into(),
                format!("@/{other}"),
                refused(&[other]),
                vec![],
            ));
        }
        for (kind, target, expect, extra_writes) in targets {
            let args: Vec<String> = out
                .args
                .iter()
                .map(|a| {
                    if *a == "{}" {
                        target.clone()
                    } else {
                        a.to_string()
                    }
                })
                .collect();
            let args: Vec<&str> = args.iter().map(String::as_str).collect();
            let mut case = Case::new(format!("{} to {kind}", out.what), &args, expect.clone());
            for (name, b) in &out.inputs {
                case = case.file(name, b);
            }
            if matches!(expect, Expect::Ok) {
                case = case.writes(&out.other_outputs);
                case.writes.extend(extra_writes);
            }
            if kind == "a read-only folder" {
                case = case.special("locked", Special::ReadOnlyFolder);
            }
            cases.push(case);
        }
    }
    cases
}

/// A file's type and bytes, for "nothing changed".
#[derive(PartialEq, Debug)]
enum Entry {
    File(Vec<u8>),
    Other(String),
}

/// Everything under `dir` (links not followed; a sparse file by its size only).
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Entry> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            let meta = std::fs::symlink_metadata(&p).unwrap();
            let rel = p.strip_prefix(dir).unwrap().to_path_buf();
            let entry = if meta.is_dir() {
                stack.push(p.clone());
                Entry::Other(format!("folder {:o}", meta_mode(&meta)))
            } else if meta.is_file() && meta.len() <= 64 << 20 {
                Entry::File(std::fs::read(&p).unwrap())
            } else {
                Entry::Other(format!("{:?} {} bytes", meta.file_type(), meta.len()))
            };
            out.insert(rel, entry);
        }
    }
    out
}

fn meta_mode(m: &std::fs::Metadata) -> u32 {
    use std::os::unix::fs::PermissionsExt;
    m.permissions().mode()
}

/// What a run did.
struct Ran {
    code: Option<i32>,
    stderr: String,
    took: Duration,
    peak_kb: i64,
}

/// Runs `args` in `dir` and waits for it with `wait4`, which gives the child's own peak resident
/// set, killing it after [`KILL_AFTER`].
fn run(args: &[String], dir: &Path, logs: &Path) -> Ran {
    let err_path = logs.join("stderr");
    let started = Instant::now();
    #[expect(
        clippy::zombie_processes,
        reason = "reaped by wait4 below, which also gives its peak memory"
    )]
    let child = Command::new(BIN)
        .args(args)
        .current_dir(dir)
        .env("NO_COLOR", "1")
        .stdin(Stdio::null())
        .stdout(std::fs::File::create(logs.join("stdout")).unwrap())
        .stderr(std::fs::File::create(&err_path).unwrap())
        .spawn()
        .unwrap();
    let pid = child.id() as libc::pid_t;
    let mut status = 0;
    // SAFETY: an all-zero rusage is a valid value for wait4 to fill in.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    loop {
        // SAFETY: `pid` is our child, not yet reaped; the pointers are to live locals.
        let r = unsafe { libc::wait4(pid, &mut status, libc::WNOHANG, &mut usage) };
        assert!(r >= 0, "wait4: {}", std::io::Error::last_os_error());
        if r == pid {
            break;
        }
        if started.elapsed() > KILL_AFTER {
            // SAFETY: signalling our own unreaped child.
            unsafe { libc::kill(pid, libc::SIGKILL) };
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    let took = started.elapsed();
    let code = libc::WIFEXITED(status).then(|| libc::WEXITSTATUS(status));
    Ran {
        code,
        stderr: std::fs::read_to_string(&err_path).unwrap_or_default(),
        took,
        peak_kb: usage.ru_maxrss,
    }
}

fn make_special(path: &Path, kind: Special) {
    match kind {
        Special::Folder => std::fs::create_dir(path).unwrap(),
        Special::ReadOnlyFolder => {
            use std::os::unix::fs::PermissionsExt;
            std::fs::create_dir(path).unwrap();
            std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o555)).unwrap();
        }
        Special::Fifo => {
            let c = CString::new(path.as_os_str().as_bytes()).unwrap();
            // SAFETY: a valid NUL-terminated path.
            assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o644) }, 0);
        }
        Special::LinkLoop => std::os::unix::fs::symlink(path.file_name().unwrap(), path).unwrap(),
        Special::LinkToZero => std::os::unix::fs::symlink("/dev/zero", path).unwrap(),
        Special::Sparse => std::fs::File::create(path)
            .unwrap()
            .set_len(1 << 30)
            .unwrap(),
    }
}

/// Runs one case; `Err` says what it broke.
fn check(case: &Case, root: &Path) -> Result<Ran, String> {
    let dir = root.join("work");
    let logs = root.join("logs");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::create_dir_all(&logs).unwrap();
    for (name, bytes) in &case.files {
        std::fs::write(dir.join(name), bytes).unwrap();
    }
    for (name, kind) in &case.specials {
        make_special(&dir.join(name), *kind);
    }
    let before = snapshot(&dir);
    let at = dir.to_str().unwrap();
    let args: Vec<String> = case
        .args
        .iter()
        .map(|a| {
            a.strip_prefix('@')
                .map_or_else(|| a.clone(), |rest| format!("{at}{rest}"))
        })
        .collect();
    let ran = run(&args, &dir, &logs);
    let after = snapshot(&dir);
    let fail = |why: String| {
        Err(format!(
            "{}: {why}\n  comply {}\n  stderr: {}",
            case.name,
            args.join(" "),
            ran.stderr.trim_end()
        ))
    };
    if ran.stderr.contains("panicked") || ran.code == Some(101) || ran.code.is_none() {
        return fail(format!(
            "panicked, was killed or ran past {KILL_AFTER:?} (exit {:?})",
            ran.code
        ));
    }
    if ran.took > TIME_LIMIT {
        return fail(format!("took {:.1} s", ran.took.as_secs_f64()));
    }
    if ran.peak_kb > MEMORY_LIMIT_KB {
        return fail(format!("peak resident set {} MB", ran.peak_kb / 1024));
    }
    let refusal = |needles: &[String]| -> Result<(), String> {
        if ran.code != Some(2) {
            return Err(format!("exit {:?}, not 2", ran.code));
        }
        let lines: Vec<&str> = ran.stderr.lines().collect();
        if lines.len() != 1 {
            return Err(format!("{} lines on stderr, not one", lines.len()));
        }
        if lines[0].chars().count() >= LINE_LIMIT {
            return Err(format!(
                "an error line of {} characters",
                lines[0].chars().count()
            ));
        }
        if !needles.iter().any(|n| lines[0].contains(n.as_str())) {
            return Err(format!("the error names none of {needles:?}"));
        }
        if before != after {
            return Err(changes(&before, &after));
        }
        Ok(())
    };
    let success = || -> Result<(), String> {
        if ran.code != Some(0) {
            return Err(format!("exit {:?}, not 0", ran.code));
        }
        let mut expected = before.keys().cloned().collect::<Vec<_>>();
        expected.extend(case.writes.iter().map(PathBuf::from));
        expected.sort();
        expected.dedup();
        let got: Vec<PathBuf> = after.keys().cloned().collect();
        if got != expected {
            return Err(format!("left {got:?}, expected {expected:?}"));
        }
        for (path, entry) in &before {
            if !case.writes.iter().any(|w| Path::new(w) == path) && after.get(path) != Some(entry) {
                return Err(format!("changed the input `{}`", path.display()));
            }
        }
        Ok(())
    };
    let verdict = match &case.expect {
        Expect::Ok => success(),
        Expect::Refused(needles) => refusal(needles),
        Expect::OkOrRefused(needles) => {
            if ran.code == Some(0) {
                success()
            } else {
                refusal(needles)
            }
        }
    };
    match verdict {
        Ok(()) => Ok(ran),
        Err(why) => fail(why),
    }
}

fn changes(before: &BTreeMap<PathBuf, Entry>, after: &BTreeMap<PathBuf, Entry>) -> String {
    let added: Vec<_> = after.keys().filter(|k| !before.contains_key(*k)).collect();
    let removed: Vec<_> = before.keys().filter(|k| !after.contains_key(*k)).collect();
    let changed: Vec<_> = before
        .keys()
        .filter(|k| after.get(*k).is_some_and(|a| Some(a) != before.get(*k)))
        .collect();
    format!(
        "left files behind or changed them: added {added:?}, removed {removed:?}, changed {changed:?}"
    )
}

#[test]
fn every_hostile_input_is_refused_in_one_sentence_or_run_without_harm() {
    let fixtures = Fixtures::make();
    let mut cases = numeric_cases();
    cases.extend(file_cases(&fixtures));
    cases.extend(output_cases(&fixtures));
    let total = cases.len();
    assert!(total >= 100, "{total} cases");

    let root = tempfile::tempdir().unwrap();
    let next = Mutex::new(cases.iter().enumerate());
    let results = Mutex::new(Vec::new());
    let threads = std::thread::available_parallelism()
        .map_or(2, |n| n.get())
        .min(4);
    std::thread::scope(|s| {
        for _ in 0..threads {
            s.spawn(|| {
                loop {
                    let Some((i, case)) = next.lock().unwrap().next() else {
                        break;
                    };
                    let r = check(case, &root.path().join(i.to_string()));
                    results.lock().unwrap().push((i, r));
                }
            });
        }
    });
    let mut results = results.into_inner().unwrap();
    results.sort_by_key(|(i, _)| *i);
    let failures: Vec<&String> = results
        .iter()
        .filter_map(|(_, r)| r.as_ref().err())
        .collect();
    let ran: Vec<(usize, &Ran)> = results
        .iter()
        .filter_map(|(i, r)| r.as_ref().ok().map(|r| (*i, r)))
        .collect();
    let exits = |c: i32| ran.iter().filter(|(_, r)| r.code == Some(c)).count();
    if let Some((i, slowest)) = ran.iter().max_by_key(|(_, r)| r.took) {
        let (j, largest) = ran.iter().max_by_key(|(_, r)| r.peak_kb).unwrap();
        println!(
            "hostile inputs: {total} cases, {} exit 2, {} exit 0, {} failed; slowest {:.2} s ({}); largest peak resident set {:.0} MB ({})",
            exits(2),
            exits(0),
            failures.len(),
            slowest.took.as_secs_f64(),
            cases[*i].name,
            largest.peak_kb as f64 / 1024.0,
            cases[*j].name,
        );
    }
    assert!(
        failures.is_empty(),
        "{} of {total} cases failed:\n{}",
        failures.len(),
        failures
            .iter()
            .map(|f| f.as_str())
            .collect::<Vec<_>>()
            .join("\n")
    );
}
