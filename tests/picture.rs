//! Pictures of the geometry (`comply plot --states`, `comply simulate --animate`): a state's
//! contacts are highlighted where they are in the picture (a vertex contact and an edge
//! contact, both panels), pictures are the same bytes for the same input, box, piece and mesh
//! parts are drawn, animations stay within their frame and size bounds, and bad input exits 2
//! with one sentence and writes nothing.

mod common;

use common::{BIN, shipped, tasks_dir};
use comply::picture::sketch::{Mark, mark};
use comply::picture::{
    AnimationFormat, Format, MAX_BYTES, MAX_FRAMES, StatePicture, render, state_grid,
    state_of_report, touch_of_sample, trial_animation,
};
use comply::sim::Baseline;
use comply::{Backend, Report, SampleOptions, SimOptions, Task};
use std::process::{Command, Output, Stdio};

fn sampled(task: &Task, samples: u64) -> Report {
    comply::sample(
        task,
        &SampleOptions {
            samples: Some(samples),
            backend: Backend::Cpu,
            ..Default::default()
        },
    )
    .expect("the task samples")
    .report
}

/// Whether `p` is the highlight's red (pure or half over a grey part).
fn red(p: &image::Rgb<u8>) -> bool {
    let [r, g, b] = p.0;
    r >= 180 && g <= 110 && b <= 110
}

fn reds_near(img: &image::RgbImage, (x, y): (f64, f64), within: i64) -> usize {
    let mut n = 0;
    for dy in -within..=within {
        for dx in -within..=within {
            let (px, py) = (x.round() as i64 + dx, y.round() as i64 + dy);
            if px >= 0
                && py >= 0
                && (px as u32) < img.width()
                && (py as u32) < img.height()
                && red(img.get_pixel(px as u32, py as u32))
            {
                n += 1;
            }
        }
    }
    n
}

/// The first state of `report` of `form`, its contact state and its representative's pose.
fn state_of_form(
    task: &Task,
    report: &Report,
    form: &str,
) -> (comply::contact::ContactState, comply::math::Pose) {
    let s = report
        .states
        .iter()
        .find(|s| s.form == form)
        .unwrap_or_else(|| panic!("a {form} state"));
    let state = state_of_report(task, s).unwrap();
    let (pose, got) = touch_of_sample(task, report.seed, s.representatives[0]).unwrap();
    assert_eq!(
        got,
        Some(state),
        "the representative regenerates into its state"
    );
    (state, pose)
}

#[test]
fn vertex_and_edge_contacts_are_highlighted_where_they_are() {
    let task = shipped("cube_on_plane");
    let report = sampled(&task, 4000);
    for form in ["(S,V)", "(S,E)"] {
        let (state, pose) = state_of_form(&task, &report, form);
        let picture = StatePicture::new(&task, &state, &pose, (240, 120));
        let png = render(Format::Png, &picture).unwrap();
        let img = image::load_from_memory(&png).unwrap().to_rgb8();
        assert_eq!(img.dimensions(), (240, 120));
        // The contact's point from the geometry itself: the moving vertex, or the moving
        // edge's midpoint, at the pose.
        let id = state.ids().next().unwrap();
        let shape = &task.scene.moving.shape;
        let f = id.moving_feature();
        let at = match (form, f.kind) {
            ("(S,V)", comply::geometry::FeatureKind::Vertex) => pose * shape.vertices[f.index],
            ("(S,E)", comply::geometry::FeatureKind::Edge) => {
                let [a, b] = shape.edges[f.index].vertices;
                let (a, b) = (pose * shape.vertices[a], pose * shape.vertices[b]);
                comply::math::Pt3::from((a.coords + b.coords) / 2.0)
            }
            other => panic!("{form}: a contact on {other:?}"),
        };
        assert!(matches!(
            (form, mark(&task.scene, id, &pose, task.contact.tolerance)),
            ("(S,V)", Mark::Point(_)) | ("(S,E)", Mark::Segment(..))
        ));
        for (panel, px) in picture.pixels(&at).into_iter().enumerate() {
            assert!(
                reds_near(&img, px, 2) >= 3,
                "{form}: panel {panel}: no highlight within 2 px of the contact at {px:?}"
            );
        }
        let all = img.pixels().filter(|p| red(p)).count();
        assert!(
            all < img.pixels().len() / 10,
            "{form}: {all} red pixels: the highlight covers the picture"
        );
        // Without the state, nothing in the picture is the highlight's colour.
        let bare = StatePicture::new(
            &task,
            &comply::contact::ContactState::EMPTY,
            &pose,
            (240, 120),
        );
        let img = image::load_from_memory(&render(Format::Png, &bare).unwrap())
            .unwrap()
            .to_rgb8();
        assert_eq!(
            img.pixels().filter(|p| red(p)).count(),
            0,
            "{form}: red without contacts"
        );
    }
}

#[test]
fn state_grids_of_box_piece_and_mesh_parts_are_the_same_bytes_every_time() {
    for name in ["cube_on_plane", "box_in_corner", "rect_peg_tray"] {
        let task = shipped(name);
        let report = sampled(&task, 3000);
        for format in [Format::Svg, Format::Png] {
            let a = state_grid(&task, &report, 4, format).unwrap();
            let b = state_grid(&task, &report, 4, format).unwrap();
            assert!(a == b, "{name}: {format:?} differs between two drawings");
            assert!(a.len() > 1000, "{name}: {format:?} of {} bytes", a.len());
        }
        let svg = String::from_utf8(state_grid(&task, &report, 4, Format::Svg).unwrap()).unwrap();
        let shown = report.states.len().min(4);
        for s in report.states.iter().take(shown) {
            assert!(svg.contains(&s.key), "{name}: state {} is captioned", s.key);
        }
    }
}

#[test]
fn a_report_of_another_task_or_without_representatives_is_bad_input() {
    let task = shipped("cube_on_plane");
    let mut report = sampled(&task, 2000);
    let other = shipped("box_in_corner");
    let e = state_grid(&other, &report, 4, Format::Svg).unwrap_err();
    assert!(
        e.is_bad_input() && e.to_string().contains("not a run of"),
        "{e}"
    );
    let e = state_grid(&task, &report, 0, Format::Svg).unwrap_err();
    assert!(e.is_bad_input(), "{e}");
    for s in &mut report.states {
        s.representatives.clear();
    }
    let e = state_grid(&task, &report, 4, Format::Svg).unwrap_err();
    assert!(
        e.is_bad_input() && e.to_string().contains("no representative samples"),
        "{e}"
    );
}

#[test]
fn a_trial_animates_within_its_frame_and_size_bounds_the_same_every_time() {
    for (name, baseline) in [
        ("block_tracking", Baseline::Push),
        ("peg_in_hole", Baseline::Tilt),
    ] {
        let task = shipped(name);
        let options = SimOptions {
            trials: 1,
            baseline,
            ..Default::default()
        };
        let trial = comply::simulate_trial(&task, None, &options, 0).unwrap();
        let gif = trial_animation(&task, &trial, 0, AnimationFormat::Gif).unwrap();
        assert!(gif.len() <= MAX_BYTES, "{name}: {} bytes", gif.len());
        assert_eq!(&gif[..6], b"GIF89a");
        use image::AnimationDecoder as _;
        let frames = image::codecs::gif::GifDecoder::new(std::io::Cursor::new(&gif))
            .unwrap()
            .into_frames()
            .collect_frames()
            .unwrap();
        let rows = trial.trace.len();
        assert!(
            frames.len() >= 2 && frames.len() <= MAX_FRAMES && frames.len() <= rows.div_ceil(3) + 1,
            "{name}: {} frames of {rows} periods",
            frames.len()
        );
        // The trial is in contact for many periods: its frames show the highlight, which a
        // palette sampled from the picture's own colours would drop for a grey.
        assert!(trial.trace.iter().filter(|r| !r.state.is_empty()).count() > 30);
        let reds = frames
            .iter()
            .map(|f| {
                f.buffer()
                    .pixels()
                    .filter(|p| red(&image::Rgb([p[0], p[1], p[2]])))
                    .count()
            })
            .max()
            .unwrap();
        assert!(
            reds >= 20,
            "{name}: at most {reds} highlight pixels in a frame"
        );
        assert!(gif == trial_animation(&task, &trial, 0, AnimationFormat::Gif).unwrap());
        let svg =
            String::from_utf8(trial_animation(&task, &trial, 0, AnimationFormat::Svg).unwrap())
                .unwrap();
        assert_eq!(
            svg.matches("<animate ").count(),
            frames.len(),
            "{name}: one animated group per frame"
        );
        assert!(svg.len() <= MAX_BYTES);
    }
}

fn comply(args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .stdin(Stdio::null())
        .output()
        .expect("the comply binary runs")
}

fn succeeded(o: &Output) {
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

fn one_sentence_exit_2(o: &Output, what: &str, says: &str) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{what}: {err}");
    assert!(err.contains(says), "{what}: {err}");
    assert_eq!(
        err.trim()
            .lines()
            .filter(|l| l.starts_with("error"))
            .count(),
        1,
        "{what}: {err}"
    );
}

#[test]
fn the_command_line_draws_states_and_animations_and_refuses_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let task = tasks_dir().join("cube_on_plane.toml");
    let t = task.to_str().unwrap();
    let r = dir.path().join("r.json");
    let rs = r.to_str().unwrap();
    let o = comply(&[
        "sample",
        t,
        "--samples",
        "2000",
        "--backend",
        "cpu",
        "--report",
        rs,
    ]);
    succeeded(&o);
    let png = dir.path().join("s.png");
    let o = comply(&[
        "plot",
        rs,
        "--states",
        png.to_str().unwrap(),
        "--task",
        t,
        "--top",
        "3",
    ]);
    succeeded(&o);
    assert_eq!(&std::fs::read(&png).unwrap()[..4], b"\x89PNG");

    let jpg = dir.path().join("s.jpg");
    one_sentence_exit_2(
        &comply(&["plot", rs, "--states", jpg.to_str().unwrap(), "--task", t]),
        "a .jpg",
        ".svg or .png",
    );
    assert!(!jpg.exists());
    let o = comply(&["plot", rs, "--states", png.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "--states without --task");

    // A report whose states kept no representatives.
    let mut v: serde_json::Value = serde_json::from_slice(&std::fs::read(&r).unwrap()).unwrap();
    for s in v["states"].as_array_mut().unwrap() {
        s["representatives"] = serde_json::json!([]);
    }
    let bare = dir.path().join("bare.json");
    std::fs::write(&bare, serde_json::to_vec(&v).unwrap()).unwrap();
    let out = dir.path().join("bare.svg");
    one_sentence_exit_2(
        &comply(&[
            "plot",
            bare.to_str().unwrap(),
            "--states",
            out.to_str().unwrap(),
            "--task",
            t,
        ]),
        "no representatives",
        "no representative samples",
    );
    assert!(!out.exists());

    // Animations: written, then an unknown extension and a trial out of range refused.
    let animate = |trials: &str, trial: &str, path: &std::path::Path| {
        comply(&[
            "simulate",
            t,
            "--baseline",
            "push",
            "--trials",
            trials,
            "--trial",
            trial,
            "--animate",
            path.to_str().unwrap(),
        ])
    };
    let gif = dir.path().join("a.gif");
    succeeded(&animate("1", "0", &gif));
    assert_eq!(&std::fs::read(&gif).unwrap()[..6], b"GIF89a");
    let mp4 = dir.path().join("a.mp4");
    one_sentence_exit_2(&animate("1", "0", &mp4), "an .mp4", ".gif or .svg");
    let svg = dir.path().join("a.svg");
    one_sentence_exit_2(&animate("2", "2", &svg), "trial 2 of 2", "--trial 2");
    assert!(!mp4.exists() && !svg.exists());
}
