//! `comply query M.cmap --wrench fx,fy,fz,mx,my,mz [--json]`

use comply::contact::StateId;
use comply::map::{ComplianceMap, Hit, ResolutionMethod};
use comply::math::Wrench;
use serde::Serialize;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct QueryArgs {
    /// The map (`.cmap`, from `comply build`).
    map: PathBuf,
    /// The sensed wrench `fx,fy,fz,mx,my,mz`: force (N) and moment about the moving part's
    /// reference point (N·m), world axes.
    #[arg(long, allow_hyphen_values = true)]
    wrench: String,
    /// Print JSON: `{"velocity", "state", "distance", "ambiguous", …}`.
    #[arg(long)]
    json: bool,
}

/// Six comma-separated finite numbers.
fn parse_wrench(text: &str) -> Result<Wrench, comply::Error> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let bad = |why: String| comply::Error::bad_input(format!("--wrench `{text}`: {why}"));
    if parts.len() != 6 {
        return Err(bad(format!(
            "expected six comma-separated numbers fx,fy,fz,mx,my,mz, got {}",
            parts.len()
        )));
    }
    let mut w = Wrench::zeros();
    for (k, p) in parts.iter().enumerate() {
        w[k] = p
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| bad(format!("`{p}` is not a finite number")))?;
    }
    Ok(w)
}

/// `comply query --json`: docs/design.md §11's keys, then more.
#[derive(Serialize)]
struct QueryJson {
    /// `[v; ω]` (m/s, rad/s), `‖S v‖ = 1`; null when there is no entry or no command.
    velocity: Option<[f64; 6]>,
    state: Option<StateId>,
    /// The state's key: derived from its contacts, the same in every run of the task (the id is
    /// a rank by count).
    key: Option<String>,
    /// Scaled distance (N) to the state's nearest representative contact wrench.
    distance: Option<f64>,
    ambiguous: bool,
    /// Whether the wrench lies within the state's reach (else an extrapolation).
    inside: bool,
    /// Whether the state's wrench cone, rather than one of its points, explains the wrench.
    cone: bool,
    /// `joint`, `majority` or `simplest` for an ambiguous wrench.
    resolution: Option<&'static str>,
    /// The state's command: `transition`, `track`, `hold` or `unrecoverable`.
    command: Option<&'static str>,
    next: Option<StateId>,
    /// Every state that explains the wrench, most likely first, weighted by sample count.
    candidates: Vec<CandidateJson>,
}

#[derive(Serialize)]
struct CandidateJson {
    state: StateId,
    key: String,
    weight: f64,
}

fn method_name(m: ResolutionMethod) -> &'static str {
    match m {
        ResolutionMethod::Joint => "joint",
        ResolutionMethod::Majority => "majority",
        ResolutionMethod::Simplest => "simplest",
    }
}

fn to_json(map: &ComplianceMap, hit: Option<&Hit>) -> QueryJson {
    match hit {
        None => QueryJson {
            velocity: None,
            state: None,
            key: None,
            distance: None,
            ambiguous: false,
            inside: false,
            cone: false,
            resolution: None,
            command: None,
            next: None,
            candidates: Vec::new(),
        },
        Some(h) => {
            let s = map.state(h.state);
            QueryJson {
                velocity: h.twist.map(Into::into),
                state: Some(h.state),
                key: Some(s.key()),
                distance: Some(h.distance),
                ambiguous: h.ambiguous,
                inside: h.inside,
                cone: h.cone,
                resolution: h.resolution.map(method_name),
                command: Some(s.command.kind()),
                next: s.command.next(),
                candidates: h
                    .candidates
                    .as_slice()
                    .iter()
                    .map(|c| CandidateJson {
                        state: c.state,
                        key: map.state(c.state).key(),
                        weight: c.weight,
                    })
                    .collect(),
            }
        }
    }
}

pub fn run(args: QueryArgs) -> anyhow::Result<ExitCode> {
    let wrench = parse_wrench(&args.wrench)?;
    let map = ComplianceMap::read(&args.map)?;
    let hit = map.query(&wrench);
    if args.json {
        super::answer(&serde_json::to_string(&to_json(&map, hit.as_ref()))?)?;
        return Ok(ExitCode::SUCCESS);
    }
    let Some(h) = hit else {
        say!(
            "no entry: no state's sensed-wrench region reaches this wrench's cell or its 3⁶ − 1 neighbours (cells of {} scaled N)",
            map.body().cell
        );
        return Ok(ExitCode::SUCCESS);
    };
    let s = map.state(h.state);
    say!(
        "state {} [{}] {}{}: {}",
        s.id,
        s.key(),
        s.form,
        if s.goal { " (goal)" } else { "" },
        s.contacts.join(", ")
    );
    match h.twist {
        Some(v) => say!(
            "velocity [v; ω] = [{:.6}, {:.6}, {:.6}, {:.6}, {:.6}, {:.6}] (m/s, rad/s; ‖S v‖ = 1)",
            v[0],
            v[1],
            v[2],
            v[3],
            v[4],
            v[5]
        ),
        None => say!("velocity: none — the state is unrecoverable"),
    }
    let command = match (h.resolution, s.command.next()) {
        (Some(ResolutionMethod::Joint), _) => {
            "a joint twist for every state that explains the wrench".to_string()
        }
        (Some(ResolutionMethod::Majority), _) => {
            "the majority's twist, flagged (no one twist serves every state here)".to_string()
        }
        (Some(ResolutionMethod::Simplest), _) => {
            "the twist of the state of the smallest wrench cone that holds the wrench, flagged"
                .to_string()
        }
        (None, Some(n)) => format!("transition to state {n}"),
        (None, None) => s.command.kind().to_string(),
    };
    say!("command: {command}");
    say!(
        "distance {:.4} scaled N to the nearest {} ({}; reach {:.4})",
        h.distance,
        if h.cone {
            "point of the state's wrench cone"
        } else {
            "representative"
        },
        if h.inside {
            "inside the state's region"
        } else {
            "outside every state's region: nearest in the neighbourhood"
        },
        s.reach
    );
    if h.candidates.len() > 1 {
        let listed: Vec<String> = h
            .candidates
            .as_slice()
            .iter()
            .map(|c| format!("{} ({:.0} %)", c.state, 100.0 * c.weight))
            .collect();
        say!("candidates by sample count: {}", listed.join(", "));
    }
    say!(
        "ambiguous: {}",
        if h.ambiguous {
            "yes — states with different commands explain this wrench"
        } else {
            "no"
        }
    );
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrenches_are_six_finite_numbers() {
        assert_eq!(
            parse_wrench("0, 0, 9.3,-0.1,0.125,0").unwrap(),
            Wrench::new(0.0, 0.0, 9.3, -0.1, 0.125, 0.0)
        );
        assert!(parse_wrench("1,2,3").is_err());
        assert!(parse_wrench("1,2,3,4,5,x").is_err());
        assert!(parse_wrench("1,2,3,4,5,inf").is_err());
    }
}
