//! `[motion]`, `[uncertainty]`, `[contact]`, `[sampling]`, `[sim]` and `[build]`: the task
//! file's numeric settings, each checked against its range.

use super::file::{
    BuildFile, ContactFile, Integer, MotionFile, S, SamplingFile, SimFile, UncertaintyFile,
};
use super::validate::{Checker, MAX_MAGNITUDE, R};
use super::{
    Approach, BuildSettings, ContactSettings, Goal, GoalCondition, Sampling, SimSettings,
    SpiralSettings, Uncertainty,
};
use std::f64::consts::{FRAC_PI_2, PI};

/// The most control periods one simulated trial may run (`sim.time_limit / sim.period`): a
/// million periods is 7.8 hours at the default 28 ms, and bounds a trial's run time.
pub const MAX_PERIODS: f64 = 1e6;

/// The most rollouts per state and action `build.rollouts` may ask for: 1 024 per action over
/// 64 states and 15 actions is about a million closed-loop rollouts.
pub const MAX_ROLLOUTS: usize = 1024;

/// The most model states `build.rollout_states` may ask the rollouts to explore: 65 536 states
/// of 15 actions is a million rollouts per rollout asked for.
pub const MAX_ROLLOUT_STATES: usize = 65_536;

/// The model states the rollouts explore when neither the task nor the caller says
/// (docs/design.md §7).
pub const DEFAULT_ROLLOUT_STATES: usize = 64;

/// The largest Coulomb friction coefficient a task may give: rubber on rough steel is about 1,
/// and above 10 every contact sticks (the cone is within 6° of a half-space).
pub const MAX_FRICTION: f64 = 10.0;

/// Whether `mu` is a friction coefficient a task may give: finite, in `[0, MAX_FRICTION]`.
pub fn friction_in_range(mu: f64) -> bool {
    (0.0..=MAX_FRICTION).contains(&mu)
}

/// The smallest contact tolerance δ (m): below it the sweep's stopping distance, not δ, decides
/// which features touch.
pub const MIN_TOLERANCE: f64 = 1e-9;

/// The smallest length scale L (m): a micrometre. Scaled moments are m / L, so a smaller L makes
/// the force part of every wrench negligible (and a larger one, up to 10⁶ m, the moment part).
pub const MIN_LENGTH_SCALE: f64 = 1e-6;

/// The tilt insertion's default tilt (rad): 5°, within the 3–10° common practice gives for a
/// chamfer-less hole.
pub const DEFAULT_TILT_ANGLE: f64 = 0.087;

/// The largest controller stiffness (N/m and N·m/rad): a position-controlled arm is ~10⁷ N/m.
pub const MAX_STIFFNESS: f64 = 1e9;

impl Checker<'_> {
    /// `[motion]`: a nonzero direction (normalised) and a positive travel.
    pub(super) fn approach(&self, m: &MotionFile) -> R<Approach> {
        Ok(Approach {
            direction: self.unit_vector(&m.direction, "motion.direction")?,
            travel: self.number(&m.travel, "motion.travel", 0.0, true, MAX_MAGNITUDE)?,
        })
    }

    /// `[uncertainty]`: radii ≥ 0; the orientation ball at most π, the direction cap at most
    /// π/2.
    pub(super) fn uncertainty(&self, u: &UncertaintyFile) -> R<Uncertainty> {
        Ok(Uncertainty {
            position: self.number(
                &u.position,
                "uncertainty.position",
                0.0,
                false,
                MAX_MAGNITUDE,
            )?,
            orientation: self.number(&u.orientation, "uncertainty.orientation", 0.0, false, PI)?,
            velocity: self.number(&u.velocity, "uncertainty.velocity", 0.0, false, FRAC_PI_2)?,
            force: self.number(&u.force, "uncertainty.force", 0.0, false, MAX_MAGNITUDE)?,
        })
    }

    /// `[contact]`: δ ≥ [`MIN_TOLERANCE`], the applied force in (0, 10⁶] N, the length scale in
    /// [[`MIN_LENGTH_SCALE`], 10⁶] m, the friction coefficient in [0, [`MAX_FRICTION`]] (default
    /// 0).
    pub(super) fn contact(&self, c: &ContactFile) -> R<ContactSettings> {
        Ok(ContactSettings {
            tolerance: {
                let t = self.number(&c.tolerance, "contact.tolerance", 0.0, true, MAX_MAGNITUDE)?;
                if t < MIN_TOLERANCE {
                    return self.err(
                        c.tolerance.span(),
                        "contact.tolerance",
                        format!(
                            "{} m is below the {MIN_TOLERANCE:e} m the sweep resolves: a touch would find no contact within it",
                            super::show_number(t)
                        ),
                    );
                }
                t
            },
            applied_force: self.number(
                &c.applied_force,
                "contact.applied_force",
                0.0,
                true,
                MAX_MAGNITUDE,
            )?,
            length_scale: self.number(
                &c.length_scale,
                "contact.length_scale",
                MIN_LENGTH_SCALE,
                false,
                MAX_MAGNITUDE,
            )?,
            friction: match &c.friction {
                Some(mu) => self.number(mu, "contact.friction", 0.0, false, MAX_FRICTION)?,
                None => 0.0,
            },
            crease_angle: match &c.crease_angle {
                Some(a) => self
                    .number(a, "contact.crease_angle", 0.0, true, 90.0)?
                    .to_radians(),
                None => crate::geometry::DEFAULT_CREASE_ANGLE,
            },
        })
    }

    /// An integer key in `[lo, hi]`, `default` when absent.
    fn integer(&self, v: &Option<S<Integer>>, key: &str, lo: i64, hi: i64, default: i64) -> R<i64> {
        let Some(x) = v else { return Ok(default) };
        let got = match *x.get_ref() {
            Integer::Int(i) if (lo..=hi).contains(&i) => return Ok(i),
            Integer::Int(i) => i.to_string(),
            Integer::Float(f) => super::show_number(f),
        };
        self.err(
            x.span(),
            key,
            format!("must be an integer in [{lo}, {hi}], got {got}"),
        )
    }

    /// `[build]`: `rollouts` in [0, [`MAX_ROLLOUTS`]], default 0; `rollout_states` in
    /// [1, [`MAX_ROLLOUT_STATES`]], default [`DEFAULT_ROLLOUT_STATES`].
    pub(super) fn build(&self, b: &BuildFile) -> R<BuildSettings> {
        Ok(BuildSettings {
            rollouts: self.integer(&b.rollouts, "build.rollouts", 0, MAX_ROLLOUTS as i64, 0)?
                as usize,
            rollout_states: self.integer(
                &b.rollout_states,
                "build.rollout_states",
                1,
                MAX_ROLLOUT_STATES as i64,
                DEFAULT_ROLLOUT_STATES as i64,
            )? as usize,
        })
    }

    /// `[sampling]`: integers in range, each defaulting to [`Sampling::default`]'s.
    pub(super) fn sampling(&self, s: &SamplingFile) -> R<Sampling> {
        let d = Sampling::default();
        let int = |v: &Option<S<Integer>>, key: &str, lo: i64, hi: i64, default: i64| {
            self.integer(v, key, lo, hi, default)
        };
        Ok(Sampling {
            samples: int(
                &s.samples,
                "sampling.samples",
                1,
                i64::MAX,
                d.samples as i64,
            )? as u64,
            seed: int(&s.seed, "sampling.seed", 0, u32::MAX as i64, d.seed as i64)? as u32,
            keep: int(&s.keep, "sampling.keep", 1, 4096, d.keep as i64)? as usize,
        })
    }

    /// `[sim]` (every key optional): `f_ref` defaults to `contact.applied_force`, `max_force` to
    /// 5 `f_ref`; the goal condition to `track` when the goal has a tracking direction. Values
    /// are at most 10⁶ (stiffness [`MAX_STIFFNESS`]), and a trial runs from one to
    /// [`MAX_PERIODS`] periods.
    pub(super) fn sim(
        &self,
        s: Option<&SimFile>,
        contact: &ContactSettings,
        goal: Option<&Goal>,
    ) -> R<SimSettings> {
        let value = |v: &Option<S<f64>>, key: &str, default: f64, open: bool| -> R<f64> {
            match v {
                Some(x) => self.number(x, key, 0.0, open, MAX_MAGNITUDE),
                None => Ok(default),
            }
        };
        let none = SimFile::default();
        let s = s.unwrap_or(&none);
        let f_ref = value(&s.f_ref, "sim.f_ref", contact.applied_force, true)?;
        let stiffness = self.stiffness(s.stiffness.as_ref())?;
        let tracks = goal.is_some_and(|g| g.track.is_some());
        let goal = self.goal_condition(s.goal.as_ref(), tracks)?;
        let period = value(&s.period, "sim.period", 0.028, true)?;
        let time_limit = value(&s.time_limit, "sim.time_limit", 20.0, true)?;
        let periods = time_limit / period;
        if periods < 1.0 {
            let (span, key) = match (&s.period, &s.time_limit) {
                (Some(p), _) => (p.span(), "sim.period"),
                (None, Some(t)) => (t.span(), "sim.time_limit"),
                (None, None) => unreachable!("the defaults make 714 periods"),
            };
            return self.err(
                span,
                key,
                format!(
                    "a control period of {} s is longer than the trial's time limit of {} s: a trial would run no period",
                    super::show_number(period),
                    super::show_number(time_limit)
                ),
            );
        }
        if periods > MAX_PERIODS {
            // Blame the key the user wrote: the time limit if given, else the period.
            let (span, key) = match (&s.time_limit, &s.period) {
                (Some(t), _) => (t.span(), "sim.time_limit"),
                (None, Some(p)) => (p.span(), "sim.period"),
                (None, None) => unreachable!("the defaults make 714 periods"),
            };
            return self.err(
                span,
                key,
                format!(
                    "a trial of {} s in control periods of {} s is {periods:.3e} periods, more than the {MAX_PERIODS:.0e} a trial may run (it would not finish): shorten `sim.time_limit` or lengthen `sim.period`",
                    super::show_number(time_limit),
                    super::show_number(period)
                ),
            );
        }
        Ok(SimSettings {
            period,
            speed: value(&s.speed, "sim.speed", 0.01, true)?,
            f_ref,
            k_f: value(&s.k_f, "sim.k_f", 0.0005, false)?,
            stiffness,
            max_force: value(&s.max_force, "sim.max_force", 5.0 * f_ref, true)?,
            time_limit,
            goal,
            spiral: {
                let d = SpiralSettings::default();
                SpiralSettings {
                    pitch: value(&s.spiral_pitch, "sim.spiral_pitch", d.pitch, true)?,
                    speed: value(&s.spiral_speed, "sim.spiral_speed", d.speed, true)?,
                    drop: value(&s.drop, "sim.drop", d.drop, true)?,
                }
            },
            tilt_angle: match &s.tilt_angle {
                Some(x) => {
                    self.number(x, "sim.tilt_angle", 0.0, true, std::f64::consts::FRAC_PI_4)?
                }
                None => DEFAULT_TILT_ANGLE,
            },
        })
    }

    /// `sim.stiffness`: six positive values (default `[2000, 2000, 2000, 20, 20, 20]`).
    fn stiffness(&self, k: Option<&S<[S<f64>; 6]>>) -> R<[f64; 6]> {
        let mut stiffness = [2000.0, 2000.0, 2000.0, 20.0, 20.0, 20.0];
        if let Some(k) = k {
            for (i, c) in k.get_ref().iter().enumerate() {
                stiffness[i] =
                    self.number(c, &format!("sim.stiffness[{i}]"), 0.0, true, MAX_STIFFNESS)?;
            }
        }
        Ok(stiffness)
    }

    /// `sim.goal`: `track` (only when the goal `tracks`, and then the default) or `insert`.
    fn goal_condition(&self, g: Option<&S<String>>, tracks: bool) -> R<GoalCondition> {
        let Some(g) = g else {
            return Ok(if tracks {
                GoalCondition::Track
            } else {
                GoalCondition::Insert
            });
        };
        match g.get_ref().as_str() {
            "track" if tracks => Ok(GoalCondition::Track),
            "track" => self.err(
                g.span(),
                "sim.goal",
                "`track` needs `goal.track`, the direction to track",
            ),
            "insert" => Ok(GoalCondition::Insert),
            other => self.err(
                g.span(),
                "sim.goal",
                format!("must be `track` or `insert`, got `{other}`"),
            ),
        }
    }
}
