//! Time per solve of the solve stage (docs/design.md §6–§7) on real states: the force QP by clarabel
//! and by the checked NNLS fast path (`ForceMethod`), and the transition SOCP with the
//! infeasibility screen (as `comply build` solves it) and by clarabel alone.
//!
//! Each task is sampled once on the CPU (10⁴ samples); its states and representatives are then
//! turned into the problems `comply build` poses — per representative sample the scaled contact
//! columns at its touch pose and the scaled applied wrench; per transition the constraints at the
//! source state's representative pose — and only the solver calls are timed. Criterion reports
//! solves/s (`Throughput::Elements`); `cargo bench --bench solve` first prints a table of mean
//! time per solve and of how the solvers ended.
//!
//! The problem sets: every representative's force QP, at most [`MAX_QPS`] of them taking the
//! states in report order; for `block_tracking` (13 states) every ordered pair's SOCP, as `build`
//! solves it for up to 64 states; for `peg_in_hole` (about 1 500 states at 10⁴ samples) every
//! state's SOCP into the goal, the first layer of `build`'s layered search.

use comply::contact::{ContactState, evaluate};
use comply::math::{Pose, Pt3};
use comply::sample::{CpuSampler, draw_sample};
use comply::solve::{
    DEFAULT_MARGIN, ForceMethod, ForceSolver, MotionConstraints, Scale, applied_wrench,
    solve_force, solve_motion, solve_motion_clarabel,
};
use comply::{Backend, BuildOptions, SampleOptions, Task};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use nalgebra::Vector6;
use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

const SAMPLES: u64 = 10_000;
/// The most force QPs timed per task (clarabel takes about 0.1 ms each).
const MAX_QPS: usize = 2_000;

/// One force QP: scaled contact columns and scaled applied wrench.
struct ForceQp {
    columns: Vec<Vector6<f64>>,
    applied: Vector6<f64>,
}

struct Problems {
    task: &'static str,
    states: usize,
    qps: Vec<ForceQp>,
    socps: Vec<MotionConstraints>,
    scale: Scale,
}

fn task(name: &str) -> Task {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("tasks/{name}.toml"));
    Task::load(path).expect("shipped tasks are valid")
}

/// The force QP of representative `index` of `state`, as `comply build` poses it.
fn force_qp(
    task: &Task,
    sampler: &CpuSampler,
    state: &ContactState,
    index: u64,
) -> Option<ForceQp> {
    let scale = Scale::new(task.contact.length_scale);
    let draw = draw_sample(task, task.sampling.seed, index);
    let pose: Pose = sampler.touch_pose(&draw).ok()?;
    let reference = Pt3::from(pose.translation.vector);
    Some(ForceQp {
        columns: state
            .ids()
            .map(|id| scale.wrench(&evaluate(&task.scene, id, &pose).h(&reference)))
            .collect(),
        applied: applied_wrench(task, &draw.direction),
    })
}

fn problems(name: &'static str) -> Problems {
    let task = task(name);
    let sampling = SampleOptions {
        samples: Some(SAMPLES),
        backend: Backend::Cpu,
        ..Default::default()
    };
    let built = comply::build(
        &task,
        &BuildOptions {
            sampling,
            ..Default::default()
        },
    )
    .expect("the shipped tasks build");
    let sampler = CpuSampler::new(&task);
    let states = &built.synthesis.states;
    let qps: Vec<ForceQp> = built
        .report
        .states
        .iter()
        .flat_map(|r| {
            let state = &states[r.id.index()].state;
            r.representatives
                .iter()
                .filter_map(|&i| force_qp(&task, &sampler, state, i))
        })
        .take(MAX_QPS)
        .collect();
    // The representative poses, as the solve stage picked them.
    let goal_index = built.synthesis.goal().index();
    let constraints = |i: usize, j: usize| {
        MotionConstraints::transition(
            &task.scene,
            task.contact.tolerance,
            &states[i].pose,
            &states[i].state,
            &states[j].state,
            Some(&states[j].pose),
        )
    };
    let n = states.len();
    let socps = if n <= comply::solve::COMPLETE_GRAPH_NODES {
        (0..n)
            .filter(|&i| i != goal_index)
            .flat_map(|i| (0..n).filter(move |&j| j != i).map(move |j| (i, j)))
            .map(|(i, j)| constraints(i, j))
            .collect()
    } else {
        (0..n)
            .filter(|&i| i != goal_index)
            .map(|i| constraints(i, goal_index))
            .collect()
    };
    Problems {
        task: name,
        states: n,
        qps,
        socps,
        scale: Scale::new(task.contact.length_scale),
    }
}

/// Mean wall time per call of `f` over `items` (µs), after one untimed pass.
fn mean_us<T>(items: &[T], mut f: impl FnMut(&T)) -> f64 {
    items.iter().for_each(&mut f);
    let t = Instant::now();
    items.iter().for_each(&mut f);
    t.elapsed().as_secs_f64() * 1e6 / items.len().max(1) as f64
}

fn summary(p: &Problems) {
    let by_nnls = p
        .qps
        .iter()
        .filter(|q| {
            solve_force(&q.columns, &q.applied, ForceMethod::CheckedNnls).solver
                == ForceSolver::Nnls
        })
        .count();
    let screened = p
        .socps
        .iter()
        .filter(|c| solve_motion(c, p.scale, DEFAULT_MARGIN).screened)
        .count();
    let feasible = p
        .socps
        .iter()
        .filter(|c| solve_motion(c, p.scale, DEFAULT_MARGIN).is_feasible())
        .count();
    let contacts = p.qps.iter().map(|q| q.columns.len()).sum::<usize>() as f64 / p.qps.len() as f64;
    println!(
        "{:<16} {:>6} states; {:>5} force QPs ({contacts:.1} contacts on average, {by_nnls} certified by NNLS); {:>5} SOCPs ({screened} screened infeasible, {feasible} feasible)",
        p.task,
        p.states,
        p.qps.len(),
        p.socps.len()
    );
    let rows: [(&str, f64); 4] = [
        (
            "force QP, clarabel",
            mean_us(&p.qps, |q| {
                black_box(solve_force(&q.columns, &q.applied, ForceMethod::Clarabel));
            }),
        ),
        (
            "force QP, checked NNLS",
            mean_us(&p.qps, |q| {
                black_box(solve_force(
                    &q.columns,
                    &q.applied,
                    ForceMethod::CheckedNnls,
                ));
            }),
        ),
        (
            "SOCP, screen + clarabel",
            mean_us(&p.socps, |c| {
                black_box(solve_motion(c, p.scale, DEFAULT_MARGIN));
            }),
        ),
        (
            "SOCP, clarabel",
            mean_us(&p.socps, |c| {
                black_box(solve_motion_clarabel(c, p.scale, DEFAULT_MARGIN));
            }),
        ),
    ];
    for (what, us) in rows {
        println!(
            "    {what:<26} {us:>9.1} µs/solve {:>10.0} solves/s",
            1e6 / us
        );
    }
}

fn solves(c: &mut Criterion) {
    let sets = [problems("block_tracking"), problems("peg_in_hole")];
    println!();
    for p in &sets {
        summary(p);
    }
    println!();
    for p in &sets {
        let mut group = c.benchmark_group(format!("force_qp/{}", p.task));
        group.sample_size(10);
        group.throughput(Throughput::Elements(p.qps.len() as u64));
        for (label, method) in [
            ("clarabel", ForceMethod::Clarabel),
            ("checked_nnls", ForceMethod::CheckedNnls),
        ] {
            group.bench_function(label, |b| {
                b.iter(|| {
                    for q in &p.qps {
                        black_box(solve_force(&q.columns, &q.applied, method));
                    }
                })
            });
        }
        group.finish();
        let mut group = c.benchmark_group(format!("transition_socp/{}", p.task));
        group.sample_size(10);
        group.throughput(Throughput::Elements(p.socps.len() as u64));
        group.bench_function("screen_then_clarabel", |b| {
            b.iter(|| {
                for s in &p.socps {
                    black_box(solve_motion(s, p.scale, DEFAULT_MARGIN));
                }
            })
        });
        group.bench_function("clarabel", |b| {
            b.iter(|| {
                for s in &p.socps {
                    black_box(solve_motion_clarabel(s, p.scale, DEFAULT_MARGIN));
                }
            })
        });
        group.finish();
    }
}

criterion_group!(benches, solves);
criterion_main!(benches);
