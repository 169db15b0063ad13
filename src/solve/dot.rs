//! The transition graph as Graphviz DOT: states as nodes labelled with their id, form, contacts
//! and count; the feasible transitions that were solved (all of them for small graphs, see
//! [`super::TransitionGraph`]) as arcs labelled with their margins. Each state's chosen arc
//! (its next state) is drawn bold, the others grey (above [`DOT_ALL_ARCS`] transitions only the
//! chosen ones are drawn); the goal is a gold double circle,
//! unrecoverable states are red and dashed.

use super::graph::{Route, TransitionGraph};
use crate::contact::StateId;

/// What a node shows.
#[derive(Clone, Debug, PartialEq)]
pub struct DotNode {
    /// The state's report id; the node is named `s<id>`.
    pub id: StateId,
    /// The state's form, e.g. `(S,E)` (docs/design.md §4).
    pub form: String,
    /// Its elementary contacts as labels, one line each: `face / vertex` or `edge x edge`.
    pub contacts: Vec<String>,
    /// Samples that ended in the state (0 for a goal no sample reached).
    pub count: u64,
}

fn escape(s: &str) -> String {
    s.replace('\\', "\\\\").replace('"', "\\\"")
}

/// Graphs with more feasible transitions than this draw only each state's chosen one.
pub const DOT_ALL_ARCS: usize = 1000;

/// DOT text of `graph` (node `i` is `nodes[i]`), with `routes` from [`TransitionGraph::routes`].
pub fn to_dot(
    graph: &TransitionGraph,
    routes: &[Option<Route>],
    nodes: &[DotNode],
    name: &str,
) -> String {
    let mut out = format!(
        "digraph \"{}\" {{\n  rankdir=LR;\n  node [shape=box, fontname=\"Helvetica\", fontsize=10];\n  edge [fontname=\"Helvetica\", fontsize=9];\n",
        escape(name)
    );
    for (i, n) in nodes.iter().enumerate() {
        let mut label = format!("{}: {}\\n", n.id, escape(&n.form));
        for c in &n.contacts {
            label.push_str(&escape(c));
            label.push_str("\\n");
        }
        label.push_str(&format!("count {}", n.count));
        let style = if i == graph.goal.index() {
            ", shape=doubleoctagon, style=filled, fillcolor=gold, penwidth=2".to_string()
        } else if routes[i].is_none() {
            ", color=red, fontcolor=red, style=dashed".to_string()
        } else {
            String::new()
        };
        out.push_str(&format!("  s{} [label=\"{label}\"{style}];\n", n.id));
    }
    let all = graph.arcs.len() <= DOT_ALL_ARCS;
    if !all {
        out.push_str(&format!(
            "  // {} feasible transitions; only each state's chosen one is drawn.\n",
            graph.arcs.len()
        ));
    }
    for (k, a) in graph.arcs.iter().enumerate() {
        let chosen = routes[a.from.index()].is_some_and(|r| r.arc == k);
        if !all && !chosen {
            continue;
        }
        let style = if chosen {
            "penwidth=2"
        } else {
            "color=gray60, fontcolor=gray40"
        };
        out.push_str(&format!(
            "  s{} -> s{} [label=\"{:.3}\", {style}];\n",
            nodes[a.from.index()].id,
            nodes[a.to.index()].id,
            a.margin
        ));
    }
    out.push_str("}\n");
    out
}
