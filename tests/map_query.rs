//! The compliance map (docs/design.md §8): held-out sensed wrenches on `block_tracking` get a twist that
//! satisfies their state's transition constraints (or a flagged ambiguous answer); queries on
//! small hand-made maps; overlap detection and its resolutions.

mod common;

use comply::contact::{ContactState, PrincipalKind, StateId, elementary, evaluate};
use comply::map::{ComplianceMap, MapMeta, MapSettings, ResolutionMethod, StateCloud, build_map};
use comply::math::{Pt3, Twist};
use comply::sample::{CpuSampler, SampleOutcome, draw_sample, sensor_error};
use comply::solve::{
    Command, DEFAULT_MARGIN, ForceMethod, MotionConstraints, Role, Row, applied_wrench, solve_force,
};
use nalgebra::Vector6;
use rustc_hash::FxHashMap;

#[test]
fn held_out_wrenches_of_block_tracking_get_twists_that_satisfy_their_states_constraints() {
    let task = common::shipped("block_tracking");
    let built = 100_000;
    let (syn, map, _) = common::build(&task, built);
    let scale = map.scale();
    let id_of: FxHashMap<ContactState, usize> =
        syn.states.iter().map(|s| (s.state, s.id.index())).collect();

    // The test must be able to fail: another state's twist rarely satisfies a state's
    // constraints. (Some do, legitimately: rotating about the −x edge to lift the +x side, as the
    // flat states do, also lifts the +x edge of state (S,E) +x, and lowers its −x vertices a
    // little at its own pose.)
    let (mut pairs, mut also) = (0, 0);
    for a in &syn.states {
        for b in syn.states.iter().filter(|b| b.id != a.id) {
            let (Some(c), Some(v)) = (&a.constraints, b.command.velocity()) else {
                continue;
            };
            pairs += 1;
            also += u32::from(c.satisfied_by(&v, 1e-6));
        }
    }
    println!(
        "{also} of {pairs} ordered pairs of states: one's twist satisfies the other's constraints"
    );
    assert!(pairs >= 56 && also * 4 < pairs, "{also} of {pairs}");

    // Held-out samples: indices the map was not built from.
    let sampler = CpuSampler::new(&task);
    let mut classifier = sampler.classifier();
    let (mut total, mut good, mut ambiguous, mut outside, mut unseen) = (0u64, 0u64, 0, 0, 0);
    let mut right_state = 0u64;
    for index in built..built + 20_000 {
        let SampleOutcome::Touch {
            pose,
            state: Some(state),
        } = sampler.outcome(index, &mut classifier)
        else {
            continue;
        };
        let Some(&id) = id_of.get(&state) else {
            unseen += 1;
            continue;
        };
        let reference = Pt3::from(pose.translation.vector);
        let columns: Vec<Vector6<f64>> =
            elementary(&task.scene, &state, &pose, task.contact.tolerance)
                .into_iter()
                .map(|c| scale.wrench(&evaluate(&task.scene, c, &pose).h(&reference)))
                .collect();
        let direction = draw_sample(&task, task.sampling.seed, index).direction;
        let force = solve_force(
            &columns,
            &applied_wrench(&task, &direction),
            ForceMethod::CheckedNnls,
        );
        let sensed = force.wrench + sensor_error(&task, index);
        // The query takes world units.
        let hit = map.query(&scale.unscale_wrench(&sensed));
        total += 1;
        let s = &syn.states[id];
        let ok = match hit {
            None => false,
            Some(h) if h.ambiguous => {
                ambiguous += 1;
                true
            }
            Some(h) => {
                outside += u64::from(!h.inside);
                right_state += u64::from(h.state.index() == id);
                match (&s.constraints, h.twist) {
                    (Some(c), Some(v)) if s.command.kind() != "hold" => c.satisfied_by(&v, 1e-6),
                    _ => h.state.index() == id,
                }
            }
        };
        good += u64::from(ok);
    }
    let rate = good as f64 / total as f64;
    let clear = total - ambiguous;
    println!(
        "{good}/{total} = {rate:.4} held-out wrenches answered correctly; {ambiguous} ambiguous, {outside} outside every reach, {unseen} in unseen states; the unambiguous answers name the sample's own state in {right_state}/{clear}"
    );
    assert!(total > 19_000, "most held-out samples touch a known state");
    assert!(rate >= 0.99, "only {rate:.4} answered correctly");
    assert!(
        (ambiguous as f64) < 0.5 * total as f64,
        "the map answers most wrenches unambiguously"
    );
    // Stronger than the constraints: an unambiguous answer names the sample's own state.
    assert!(right_state as f64 >= 0.99 * clear as f64);
}

fn meta() -> MapMeta {
    MapMeta {
        task: "synthetic".into(),
        task_fingerprint: "0".into(),
        seed: 0,
        samples: 100,
        keep: 64,
        length_scale: 0.05,
        sensor_radius: 0.5,
        built_by: "test".into(),
    }
}

fn row(role: Role, contact: Option<u32>, h: [f64; 6]) -> Row {
    Row { role, contact, h }
}

fn cloud(id: u32, count: u64, at: [f64; 6], velocity: [f64; 6], rows: Vec<Row>) -> StateCloud {
    StateCloud {
        id: StateId(id),
        contacts: vec![format!("c{id}")],
        form: "(S,V)".into(),
        count,
        goal: false,
        command: Command::Transition {
            next: StateId(0),
            velocity,
            margin: 1.0,
        },
        constraints: Some(MotionConstraints { rows }),
        points: vec![Vector6::from(at)],
        cones: Vec::new(),
    }
}

const X: [f64; 6] = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
const Y: [f64; 6] = [0.0, 1.0, 0.0, 0.0, 0.0, 0.0];

fn map_of(clouds: Vec<StateCloud>) -> (ComplianceMap, comply::map::Overlap) {
    build_map(meta(), clouds, &MapSettings::new(0.5, DEFAULT_MARGIN))
        .expect("the map fits its budget")
}

#[test]
fn a_query_finds_its_state_reports_the_distance_and_says_when_it_extrapolates() {
    let a = [0.1, 0.2, 9.0, 1.0, 2.0, 0.0];
    let b = [0.1, 0.2, 9.0, -2.0, 2.0, 0.0];
    let (map, overlap) = map_of(vec![
        cloud(0, 10, a, X, vec![row(Role::Lose, Some(1), X)]),
        cloud(1, 10, b, Y, vec![row(Role::Lose, Some(2), Y)]),
    ]);
    assert_eq!(map.ambiguous_entries(), 0);
    assert_eq!(overlap.cells(0, 1), 0, "the clouds are 3 N apart");
    assert!(overlap.cells(0, 0) > 64 && overlap.cells(0, 0) < 729);
    assert_eq!(
        overlap.pairs.len(),
        2,
        "only the states with themselves: {overlap:?}"
    );

    let q = |w: [f64; 6]| map.query_scaled(&Vector6::from(w));
    let h = q(a).unwrap();
    assert_eq!(
        (h.state, h.distance, h.inside, h.ambiguous),
        (StateId(0), 0.0, true, false)
    );
    assert_eq!(h.twist, Some(Twist::from(X)));
    let near = [0.1, 0.2, 9.0, -1.6, 2.0, 0.0];
    let h = q(near).unwrap();
    assert_eq!((h.state, h.inside), (StateId(1), true));
    assert!((h.distance - 0.4).abs() < 1e-12);
    // Outside both reaches, but in the neighbourhood of b's cells: b, marked outside.
    let beyond = [0.1, 0.2, 9.0, -2.8, 2.0, 0.0];
    let h = q(beyond).unwrap();
    assert_eq!((h.state, h.inside), (StateId(1), false));
    assert!((h.distance - 0.8).abs() < 1e-12);
    // Free space: nothing near.
    assert!(q([0.0; 6]).is_none());
    // A wrench beyond every cell (a faulty sensor's 1e300 N, or ∞): no entry, and no overflow
    // of its cell key ± the search radius (found by the `cmap_loader` fuzz target).
    for far in [1e300, -1e300, f64::INFINITY, f64::MAX] {
        assert!(q([far; 6]).is_none(), "{far}");
        assert!(q([0.1, 0.2, 9.0, far, 2.0, 0.0]).is_none(), "{far}");
    }
    // World units in, scaled inside: m/L with L = 0.05.
    let world = Vector6::new(0.1, 0.2, 9.0, 1.0 * 0.05, 2.0 * 0.05, 0.0);
    assert_eq!(map.query(&world).unwrap().state, StateId(0));
}

#[test]
fn overlapping_states_are_resolved_jointly_where_one_twist_serves_both() {
    let at = [0.0, 0.0, 10.0, 0.0, 0.0, 0.0];
    let (map, overlap) = map_of(vec![
        cloud(0, 30, at, X, vec![row(Role::Lose, Some(1), X)]),
        cloud(1, 20, at, Y, vec![row(Role::Track, None, Y)]),
    ]);
    assert!(map.ambiguous_entries() > 0);
    assert_eq!(overlap.cells(0, 1), overlap.cells(0, 0), "the same cells");
    assert_eq!(overlap.cells(1, 0), overlap.cells(0, 1), "symmetric");
    assert_eq!(overlap.ambiguous(0, 1), overlap.cells(0, 1));
    let h = map.query_scaled(&Vector6::from(at)).unwrap();
    assert!(h.ambiguous && h.inside);
    assert_eq!(h.resolution, Some(ResolutionMethod::Joint));
    let v = h.twist.unwrap();
    assert!(v[0] > 0.7 && v[1] > 0.7, "serves +x and +y: {v:?}");
    for s in 0..2 {
        let c = map.state(StateId(s)).constraints.as_ref().unwrap();
        assert!(c.satisfied_by(&v, 1e-9));
    }
}

#[test]
fn conflicting_overlaps_fall_back_to_the_majority_flagged() {
    let at = [0.0, 0.0, 10.0, 0.0, 0.0, 0.0];
    let minus_x = [-1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    let (map, _) = map_of(vec![
        // 0 opens contact 1 along +x; 1 closes it; 2 wants −x, 3 wants +y: only 3 can join 0.
        cloud(0, 50, at, X, vec![row(Role::Lose, Some(1), X)]),
        cloud(1, 40, at, minus_x, vec![row(Role::Acquire, Some(1), X)]),
        cloud(2, 30, at, minus_x, vec![row(Role::Lose, Some(2), minus_x)]),
        cloud(3, 20, at, Y, vec![row(Role::Track, None, Y)]),
    ]);
    let h = map.query_scaled(&Vector6::from(at)).unwrap();
    assert!(h.ambiguous);
    assert_eq!(h.resolution, Some(ResolutionMethod::Majority));
    assert_eq!(h.state, StateId(0), "the state with the most samples");
    let r = &map.body().resolutions[0];
    assert_eq!(
        r.served,
        vec![StateId(0), StateId(3)],
        "the majority's coalition"
    );
    let v = h.twist.unwrap();
    assert!(
        map.state(StateId(0))
            .constraints
            .as_ref()
            .unwrap()
            .satisfied_by(&v, 1e-9)
    );
    assert!(
        map.state(StateId(3))
            .constraints
            .as_ref()
            .unwrap()
            .satisfied_by(&v, 1e-9)
    );
    assert!(
        !map.state(StateId(2))
            .constraints
            .as_ref()
            .unwrap()
            .satisfied_by(&v, 1e-9)
    );
}

#[test]
fn states_with_the_same_command_do_not_make_a_cell_ambiguous() {
    let at = [0.0, 0.0, 10.0, 0.0, 0.0, 0.0];
    let mut a = cloud(0, 5, at, X, vec![]);
    let mut b = cloud(1, 5, at, X, vec![]);
    a.command = Command::Unrecoverable;
    b.command = Command::Unrecoverable;
    a.constraints = None;
    b.constraints = None;
    let (map, overlap) = map_of(vec![a, b]);
    assert_eq!(map.ambiguous_entries(), 0);
    assert!(overlap.cells(0, 1) > 0 && overlap.ambiguous(0, 1) == 0);
    let h = map.query_scaled(&Vector6::from(at)).unwrap();
    assert!(!h.ambiguous && h.twist.is_none(), "unrecoverable: no twist");
}

/// xorshift64*.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn vector(&mut self, half: f64) -> Vector6<f64> {
        Vector6::from_fn(|_, _| (2.0 * self.next() - 1.0) * half)
    }
}

#[test]
fn both_query_paths_agree_with_their_brute_force_definitions() {
    let mut rng = Rng(0x1234_5678_9abc_def1);
    // Twelve states, clouds of 1–9 points, crowded enough to overlap.
    let clouds: Vec<StateCloud> = (0..12)
        .map(|s| {
            let centre = rng.vector(1.5);
            let n = 1 + (rng.next() * 9.0) as usize;
            let mut c = cloud(
                s,
                10 + s as u64,
                [0.0; 6],
                X,
                vec![row(Role::Lose, Some(s), X)],
            );
            c.points = (0..n).map(|_| centre + rng.vector(0.3)).collect();
            c.command = Command::Transition {
                next: StateId(0),
                velocity: rng.vector(1.0).normalize().into(),
                margin: 1.0,
            };
            c
        })
        .collect();
    let (map, _) = map_of(clouds);
    let body = map.body();
    let reach = |p: usize| body.states[body.point_states[p].index()].reach;
    let (mut inside, mut outside, mut none) = (0, 0, 0);
    for i in 0..20_000 {
        let q = if i % 2 == 0 {
            let p = (rng.next() * body.points.len() as f64) as usize;
            Vector6::from(body.points[p]) + rng.vector(0.45)
        } else {
            rng.vector(3.0)
        };
        let dist = |p: usize| (Vector6::from(body.points[p]) - q).norm();
        let hit = map.query_scaled(&q);
        // Inside: the nearest point whose reach holds q.
        let within = (0..body.points.len())
            .filter(|&p| dist(p) <= reach(p))
            .min_by(|&a, &b| dist(a).total_cmp(&dist(b)));
        if let Some(p) = within {
            let h = hit.expect("a wrench within reach has an answer");
            assert!(h.inside);
            assert!((h.distance - dist(p)).abs() < 1e-12);
            if !h.ambiguous {
                assert_eq!(h.state, body.point_states[p]);
            }
            inside += 1;
            continue;
        }
        // Outside: the nearest point whose reach touches the 3⁶ block of cells around q.
        let key = comply::map::Grid::new(body.cell).key(&q);
        let to_block = |p: usize| {
            (0..6)
                .map(|k| {
                    let (lo, hi) = (
                        (key[k] - 1) as f64 * body.cell,
                        (key[k] + 2) as f64 * body.cell,
                    );
                    let x = body.points[p][k];
                    let g = (lo - x).max(x - hi).max(0.0);
                    g * g
                })
                .sum::<f64>()
                .sqrt()
        };
        let near = (0..body.points.len())
            .filter(|&p| to_block(p) <= reach(p))
            .min_by(|&a, &b| dist(a).total_cmp(&dist(b)));
        match (near, hit) {
            (Some(p), Some(h)) => {
                assert!(!h.inside && !h.ambiguous);
                assert_eq!(h.state, body.point_states[p]);
                assert!((h.distance - dist(p)).abs() < 1e-12);
                outside += 1;
            }
            (None, None) => none += 1,
            (n, h) => panic!("brute force {n:?}, query {h:?} at {q:?}"),
        }
    }
    assert!(
        inside > 1000 && outside > 1000 && none > 1000,
        "{inside} {outside} {none}"
    );
}

#[test]
fn a_map_over_its_budget_coarsens_its_cells_or_says_why_not() {
    let clouds = || -> Vec<StateCloud> {
        let mut rng = Rng(0xfeed);
        (0..6)
            .map(|s| {
                let mut c = cloud(s, 10, [0.0; 6], X, vec![row(Role::Lose, Some(s), X)]);
                let centre = rng.vector(3.0);
                c.points = (0..8).map(|_| centre + rng.vector(0.3)).collect();
                c
            })
            .collect()
    };
    let fine = build_map(meta(), clouds(), &MapSettings::new(0.5, DEFAULT_MARGIN))
        .unwrap()
        .0;
    let listings = fine.body().cell_points.len() as u64;
    assert_eq!(fine.body().cell, 0.5, "within the default budget");
    let tight = MapSettings {
        max_listings: listings / 4,
        ..MapSettings::new(0.5, DEFAULT_MARGIN)
    };
    let coarse = build_map(meta(), clouds(), &tight).unwrap().0;
    assert!(
        coarse.body().cell >= 1.0,
        "coarsened to {}",
        coarse.body().cell
    );
    assert!((coarse.body().cell_points.len() as u64) < listings);
    // The same wrenches find the same states.
    for p in &fine.body().points {
        let q = Vector6::from(*p);
        assert_eq!(
            fine.query_scaled(&q).map(|h| h.state),
            coarse.query_scaled(&q).map(|h| h.state)
        );
    }
    let refuse = MapSettings {
        coarsen: false,
        ..tight
    };
    let e = build_map(meta(), clouds(), &refuse).unwrap_err();
    assert_eq!(e.cell, 0.5);
    assert!(e.to_string().contains("larger cell size"), "{e}");
}

/// A state known by one point — its cone's no-moment wrench — and by its cone of three
/// generators, beside a state of opposed generators (no circular bound).
fn cone_map() -> ComplianceMap {
    let g = [
        Vector6::new(0.0, 0.0, 1.0, 1.0, 0.0, 0.0).normalize(),
        Vector6::new(0.0, 0.0, 1.0, -1.0, 1.0, 0.0).normalize(),
        Vector6::new(0.0, 0.0, 1.0, 0.0, -1.0, 0.0).normalize(),
    ];
    let centre: Vector6<f64> = g.iter().sum::<Vector6<f64>>() * 4.0;
    let mut face = cloud(0, 50, centre.into(), X, vec![row(Role::Lose, Some(1), X)]);
    face.cones = vec![g.to_vec()];
    let opposed = [
        Vector6::new(1.0, 0.0, 0.0, 0.0, 0.0, 1.0).normalize(),
        Vector6::new(-1.0, 0.0, 0.0, 0.0, 0.0, 1.0).normalize(),
    ];
    let mut walls = cloud(
        1,
        10,
        (opposed[0] * 6.0).into(),
        Y,
        vec![row(Role::Lose, Some(2), Y)],
    );
    walls.cones = vec![opposed.to_vec()];
    map_of(vec![face, walls]).0
}

#[test]
fn a_wrench_between_a_states_points_but_inside_its_cone_is_the_states() {
    let map = cone_map();
    let g: Vec<Vector6<f64>> = map.state(StateId(0)).cones[0]
        .iter()
        .map(|g| Vector6::from(*g))
        .collect();
    // Most of the load on the first contact: 8 scaled N from the only point.
    let wound = g[0] * 9.0 + g[1] * 1.0 + g[2] * 2.0;
    assert!(
        map.point_hit_scaled(&wound).is_none(),
        "no point reaches it"
    );
    let h = map.query_scaled(&wound).expect("the cone holds it");
    assert_eq!(
        (h.state, h.inside, h.cone, h.ambiguous),
        (StateId(0), true, true, false)
    );
    assert!(h.distance < 1e-9, "{}", h.distance);
    assert_eq!(h.twist, Some(Twist::from(X)));
    assert!((map.scale().wrench(&h.signature) - wound).norm() < 1e-9);
    // Within the sensor radius of the cone, still; beyond it, not.
    let off = Vector6::new(0.0, 0.3, 0.0, 0.0, 0.0, 0.0);
    assert!(map.cone_hit_scaled(&(wound + off)).is_some());
    assert!(map.cone_hit_scaled(&(wound + off * 3.0)).is_none());
    // Opposed wall contacts: their whole span of moments about z, at any force between them.
    let h = map
        .cone_hit_scaled(&Vector6::new(0.3, 0.0, 0.0, 0.0, 0.0, 2.0))
        .expect("inside the walls' cone");
    assert_eq!((h.state, h.cone), (StateId(1), true));
}

#[test]
fn the_cone_query_finds_exactly_the_states_whose_cones_hold_the_wrench() {
    let map = cone_map();
    let body = map.body();
    let mut rng = Rng(0xc0de);
    let (mut held, mut free) = (0, 0);
    for i in 0..5_000 {
        // Nonnegative combinations of one state's generators, moved by up to 0.8 scaled N a component.
        let cone = &body.states[i % 2].cones[0];
        let q = cone
            .iter()
            .map(|g| Vector6::from(*g) * (6.0 * rng.next()))
            .sum::<Vector6<f64>>()
            + rng.vector(0.8);
        // Brute force: every state's distance to its cone by nonnegative least squares.
        let holding: Vec<StateId> = body
            .states
            .iter()
            .filter(|s| {
                s.cones.iter().any(|cone| {
                    let g: Vec<Vector6<f64>> = cone.iter().map(|g| Vector6::from(*g)).collect();
                    let x = comply::solve::nnls(&g, &q).expect("a small NNLS finishes");
                    let p: Vector6<f64> = g.iter().zip(&x).map(|(g, x)| g * *x).sum();
                    (p - q).norm() <= s.reach && p.norm() > s.reach
                })
            })
            .map(|s| s.id)
            .collect();
        match map.cone_hit_scaled(&q) {
            Some(h) => {
                let mut listed: Vec<StateId> =
                    h.candidates.as_slice().iter().map(|c| c.state).collect();
                listed.sort_unstable();
                assert_eq!(listed, holding, "at {q:?}");
                assert!(holding.contains(&h.state));
                assert_eq!(h.ambiguous, holding.len() > 1);
                held += 1;
            }
            None => {
                assert!(
                    holding.is_empty(),
                    "the bound passed over {holding:?} at {q:?}"
                );
                free += 1;
            }
        }
    }
    assert!(held > 200 && free > 200, "{held} {free}");
    // Every cone holds the zero wrench, as free space does: no contact.
    assert!(map.cone_hit_scaled(&Vector6::zeros()).is_none());
    assert!(map.cone_hit_scaled(&(Vector6::from(Y) * 0.4)).is_none());
}

/// Issue 13's case: the peg flat on the block, its spring wound up so that the load has moved
/// toward one corner. The sensed wrench is then far from every no-moment signature the samples
/// gave, and the map used to answer it by extrapolation or not at all; it lies in the state's
/// wrench cone, which the query now tests.
#[test]
fn a_flat_peg_with_a_wound_up_moment_is_identified_by_its_wrench_cone() {
    let task = common::shipped("block_tracking");
    let (syn, map, _) = common::build(&task, 20_000);
    let scale = map.scale();
    // The flat state: the peg's bottom face on the block's top face (`FF`, its four corners
    // the contacts of its cone).
    let flat = syn
        .states
        .iter()
        .filter(|s| {
            s.state.len() == 1
                && s.state.ids().next().unwrap().principal_kind() == PrincipalKind::FF
        })
        .max_by_key(|s| s.count)
        .expect("the peg lands flat");
    let cones = &map.state(flat.id).cones;
    // A cone per spread representative, by the corners within δ there: three or four.
    assert!(cones.len() > 1 && cones.iter().all(|c| c.len() == 3 || c.len() == 4));
    let four = cones
        .iter()
        .find(|c| c.len() == 4)
        .expect("a representative lies flat on all four corners");
    let cone: Vec<Vector6<f64>> = four.iter().map(|g| Vector6::from(*g)).collect();
    // Each contact alone carrying the applied force's push-back along −d₀: the cut cone's
    // corners; the no-moment wrench is near their mean.
    let d0 = task.motion.direction;
    let f_a = task.contact.applied_force;
    let corner = |g: &Vector6<f64>| g * (f_a / -d0.dot(&g.fixed_rows::<3>(0)));
    let centre: Vector6<f64> = cone.iter().map(corner).sum::<Vector6<f64>>() / 4.0;
    let policy = comply::sim::MapPolicy::new(map.clone(), &task);
    let mut identified = 0;
    for g in &cone {
        for t in [0.4, 0.55, 0.7] {
            let wound = centre + (corner(g) - centre) * t;
            let moment = scale.unscale_wrench(&wound).fixed_rows::<3>(3).norm();
            let old = map.point_hit_scaled(&wound);
            assert!(
                old.is_none_or(|h| h.state != flat.id),
                "a point of the flat state explains the wound-up wrench at t = {t} ({moment:.3} N·m)"
            );
            let hit = policy
                .identify(&scale.unscale_wrench(&wound))
                .expect("the wound-up wrench is known");
            println!(
                "t = {t}: moment {moment:.3} N·m, state {} {:?} cone {} ambiguous {} candidates {:?}",
                hit.state,
                map.state(hit.state).contacts,
                hit.cone,
                hit.ambiguous,
                hit.candidates.as_slice()
            );
            assert!(hit.inside && hit.cone);
            if t < 0.6 {
                identified += u32::from(hit.state == flat.id);
            } else {
                // Seventy per cent of the way, the wrench is within the sensor radius of the cone
                // of the line contact on the corner's edge too: ambiguous, the flat state a
                // candidate, the chosen one (by sample count) an edge or a corner of the flat
                // face on the same block face.
                assert!(hit.candidates.as_slice().iter().any(|c| c.state == flat.id));
                let chosen = map.state(hit.state);
                let of_flat = map.state(flat.id);
                assert_eq!(of_flat.contacts, ["block:+z / peg:-z"]);
                assert!(
                    chosen
                        .contacts
                        .iter()
                        .all(|c| c.starts_with("block:+z / peg:") && c.ends_with("-z")),
                    "{:?}",
                    chosen.contacts
                );
            }
        }
    }
    assert_eq!(
        identified, 8,
        "every wound-up wrench short of 0.6 is the flat state's"
    );
}
