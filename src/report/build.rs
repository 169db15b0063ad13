//! The keys `comply build` adds to a sampling report (docs/design.md §11): per state the contact wrench,
//! next state, margin and velocity; the map's size, ambiguity and overlap; solve timing.

use super::Report;
use crate::map::{ComplianceMap, Overlap, ResolutionMethod};
use crate::solve::Synthesis;
use nalgebra::Vector6;
use serde::{Deserialize, Serialize};

/// Componentwise statistics of the contact wrench `w_c = [f; m]` (N, N·m).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WrenchStats {
    /// The mean over the representatives whose force QP was usable.
    pub mean: [f64; 6],
    /// The smallest value of each component over them.
    pub min: [f64; 6],
    /// The largest value of each component over them.
    pub max: [f64; 6],
}

/// One representative's contact wrench, as the map holds it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RepresentativeWrench {
    /// The representative's sample index.
    pub index: u64,
    /// Its contact wrench `w_c = W x*` (`[f; m]`, N and N·m, noise-free).
    pub wrench: [f64; 6],
}

/// The map in numbers.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MapSummary {
    /// Occupied cells.
    pub entries: u64,
    /// Representative contact wrenches behind them.
    pub points: u64,
    /// Cells where states with different commands meet.
    pub ambiguous: u64,
    /// Of those, resolved by a joint SOCP.
    pub joint: u64,
    /// Of those, resolved by the majority (flagged).
    pub majority: u64,
    /// Cell side (scaled N).
    pub cell: f64,
    /// Sensor radius `uncertainty.force` (scaled N).
    pub sensor_radius: f64,
    /// The length scale `L` (m) of the scaled wrench space `[f; m/L]` the map's cells and
    /// sensor radius live in; absent in reports of older builds.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length_scale: Option<f64>,
}

impl Report {
    /// Adds the build's keys. `synthesis` and the map hold the report's states, by id.
    pub fn add_build(
        &mut self,
        synthesis: &Synthesis,
        map: &ComplianceMap,
        overlap: Overlap,
        map_s: f64,
    ) {
        assert_eq!(
            self.states.len(),
            synthesis.states.len(),
            "the report lists every solved state"
        );
        let scale = synthesis.scale;
        for (r, s) in self.states.iter_mut().zip(&synthesis.states) {
            assert_eq!(r.id, s.id);
            let w: Vec<Vector6<f64>> = s
                .signatures
                .iter()
                .map(|g| scale.unscale_wrench(&g.force.wrench))
                .collect();
            if !w.is_empty() {
                let mean = w.iter().sum::<Vector6<f64>>() / w.len() as f64;
                let min = w.iter().fold(w[0], |a, b| a.inf(b));
                let max = w.iter().fold(w[0], |a, b| a.sup(b));
                r.wrench = Some(WrenchStats {
                    mean: mean.into(),
                    min: min.into(),
                    max: max.into(),
                });
                r.representative_wrenches = Some(
                    s.signatures
                        .iter()
                        .zip(&w)
                        .map(|(g, w)| RepresentativeWrench {
                            index: g.index,
                            wrench: (*w).into(),
                        })
                        .collect(),
                );
                r.residual = Some(
                    s.signatures
                        .iter()
                        .map(|g| g.force.residual.norm())
                        .sum::<f64>()
                        / w.len() as f64,
                );
            }
            r.next = Some(s.command.next());
            r.margin = Some(s.command.margin());
            r.velocity = Some(s.command.velocity().map(Into::into));
            r.command = Some(s.command.kind().to_string());
            r.solve_s = Some(s.force_s + s.transition_s);
        }
        self.goal = Some(synthesis.goal());
        self.unrecoverable = Some(
            synthesis
                .states
                .iter()
                .filter(|s| s.command.kind() == "unrecoverable")
                .map(|s| s.id)
                .collect(),
        );
        let body = map.body();
        let by = |m: ResolutionMethod| {
            body.cells
                .iter()
                .filter(|c| {
                    c.resolution
                        .is_some_and(|r| body.resolutions[r as usize].method == m)
                })
                .count() as u64
        };
        self.map = Some(MapSummary {
            entries: map.entries() as u64,
            points: body.points.len() as u64,
            ambiguous: map.ambiguous_entries() as u64,
            joint: by(ResolutionMethod::Joint),
            majority: by(ResolutionMethod::Majority),
            cell: body.cell,
            sensor_radius: body.meta.sensor_radius,
            length_scale: Some(body.meta.length_scale),
        });
        self.overlap = Some(overlap);
        self.solver = Some(synthesis.counts);
        self.timing.force_s = Some(synthesis.timing.force_s);
        self.timing.transition_s = Some(synthesis.timing.transition_s);
        self.timing.map_s = Some(map_s);
        self.timing.solve_s = Some(synthesis.timing.force_s + synthesis.timing.transition_s);
    }
}
