//! Planner (b): A* on a pose lattice, in the spirit of Buschbaum et al. 2017 (IJCARS 12:1369,
//! a modified A* for a collision-free path of least muscle force).
//!
//! The lattice has four coordinates `(i, j, k, u)`: the fracture centre at
//! `p = p_start + (i h_x, j h_y, k h_z)` and the orientation `R = exp((u/K) [θ]×) R_start`, a
//! fraction `u/K` of the way along the single rotation `θ` from the start orientation to the
//! goal's. The steps `h` are the case's lattice step adjusted so that the goal is a lattice node.
//! A node moves to its 8 neighbours (±1 in one coordinate): a translation along a fixed axis of
//! B, or a rotation about the fixed axis `θ/|θ|` through the fracture centre, so the path
//! replays as Table 1-style translate and rotate actions.
//!
//! Edge cost, the force-weighted length (the trapezoid rule along the edge):
//!
//! ```text
//!   c(a, b) = ℓ(a, b) · (w_ℓ + w_m (f_m(a) + f_m(b))/2 + w_r (f_r(a) + f_r(b))/2)
//!   ℓ = |Δp| + ρ |Δθ|   (mm),   f_m, f_r: quasi-static peak muscle and rod forces (N)
//! ```
//!
//! Heuristic `h(n) = w_ℓ · (|p_goal - p| + ρ |θ(n → goal)|)`, the weighted geodesic distance:
//! every edge costs at least `w_ℓ ℓ` and `ℓ` is at least the drop in geodesic distance
//! (triangle inequality), so `h` is admissible and consistent, and A* returns a least-cost
//! lattice path. Nodes and edges that break a pose constraint (clearance at samples no more than
//! the case's sample step apart, stroke, forces, condition) are not in the graph. The peak
//! forces and duration are measured on the result, not minimised by A* itself.

use super::case::FractureCase;
use super::evaluate::PoseEvaluator;
use super::plan::{interpolate, rotation_between, Plan, SegmentKind};
use crate::mechanics::pose::Pose;
use nalgebra::{UnitQuaternion, Vector3};
use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap};
use std::hash::Hash;

/// A graph searched by [`astar`].
pub trait Graph {
    /// A node.
    type Node: Copy + Eq + Hash;
    /// Append the neighbours of `n` and the edge costs (>= 0) to `out`.
    fn neighbours(&mut self, n: Self::Node, out: &mut Vec<(Self::Node, f64)>);
    /// A lower bound of the cost from `n` to the goal.
    fn heuristic(&self, n: Self::Node) -> f64;
}

/// Why A* found no path.
#[derive(Debug, Clone, PartialEq)]
pub enum SearchFailure {
    /// Every reachable node was expanded.
    Exhausted {
        /// Nodes expanded.
        expanded: usize,
    },
    /// The node budget ran out.
    Budget {
        /// Nodes expanded.
        expanded: usize,
    },
}

#[derive(PartialEq)]
struct Open<N> {
    f: f64,
    g: f64,
    node: N,
}

impl<N: PartialEq> Eq for Open<N> {}

impl<N: PartialEq> PartialOrd for Open<N> {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl<N: PartialEq> Ord for Open<N> {
    /// A min-heap on f, ties broken towards the larger g (deeper nodes first).
    fn cmp(&self, other: &Self) -> Ordering {
        other.f.total_cmp(&self.f).then(self.g.total_cmp(&other.g))
    }
}

/// A* from `start` to `goal`: the node path and its cost, expanding at most `budget` nodes;
/// `progress` is called with the number of expanded nodes every 256 expansions.
pub fn astar<G: Graph>(
    graph: &mut G,
    start: G::Node,
    goal: G::Node,
    budget: usize,
    mut progress: impl FnMut(usize),
) -> Result<(Vec<G::Node>, f64), SearchFailure> {
    let mut best: HashMap<G::Node, (f64, Option<G::Node>)> = HashMap::new();
    let mut closed: std::collections::HashSet<G::Node> = std::collections::HashSet::new();
    let mut open = BinaryHeap::new();
    best.insert(start, (0.0, None));
    open.push(Open {
        f: graph.heuristic(start),
        g: 0.0,
        node: start,
    });
    let mut expanded = 0;
    let mut nbrs = Vec::new();
    while let Some(Open { g, node, .. }) = open.pop() {
        if closed.contains(&node) {
            continue;
        }
        if node == goal {
            let mut path = vec![goal];
            let mut cur = goal;
            while let Some(&(_, Some(parent))) = best.get(&cur) {
                path.push(parent);
                cur = parent;
            }
            path.reverse();
            return Ok((path, g));
        }
        closed.insert(node);
        expanded += 1;
        if expanded % 256 == 0 {
            progress(expanded);
        }
        if expanded > budget {
            return Err(SearchFailure::Budget { expanded });
        }
        nbrs.clear();
        graph.neighbours(node, &mut nbrs);
        for &(m, cost) in &nbrs {
            if closed.contains(&m) {
                continue;
            }
            let gm = g + cost;
            if best.get(&m).is_none_or(|&(old, _)| gm < old) {
                best.insert(m, (gm, Some(node)));
                open.push(Open {
                    f: gm + graph.heuristic(m),
                    g: gm,
                    node: m,
                });
            }
        }
    }
    Err(SearchFailure::Exhausted { expanded })
}

/// A lattice node `(i, j, k, u)`.
pub type LatticeNode = [i32; 4];

/// The reduction lattice of one case.
pub struct ReductionLattice<'a> {
    case: &'a FractureCase,
    eval: &'a PoseEvaluator<'a>,
    steps: Vector3<f64>,
    rotation: Vector3<f64>,
    rotation_steps: i32,
    lo: [i32; 3],
    hi: [i32; 3],
    goal: LatticeNode,
    /// Node data, or `None` when the node breaks a constraint.
    nodes: HashMap<LatticeNode, Option<NodeData>>,
    /// Whether the edge between two nodes (the smaller node first) stays clear: an edge is
    /// reached from both of its ends, and checked once.
    edges: HashMap<(LatticeNode, LatticeNode), bool>,
}

/// What the search needs of a node that holds every constraint.
#[derive(Debug, Clone, Copy)]
struct NodeData {
    /// Peak muscle force (N).
    peak_muscle: f64,
    /// Peak rod force (N).
    peak_leg: f64,
    /// Clearance of the fragment ends (m).
    clearance: f64,
}

impl<'a> ReductionLattice<'a> {
    /// The lattice of `case`: the box spanned by start and goal, widened by 40 mm distally, 10 mm
    /// proximally and 20 mm sideways.
    pub fn new(case: &'a FractureCase, eval: &'a PoseEvaluator<'a>) -> Self {
        let s = &case.planner;
        let d = case.goal.position - case.start.position;
        let mut steps = Vector3::repeat(s.lattice_step_m);
        let mut goal = [0; 4];
        for a in 0..3 {
            if d[a].abs() > 1e-12 {
                let n = (d[a].abs() / s.lattice_step_m).round().max(1.0);
                steps[a] = d[a].abs() / n;
                goal[a] = (n as i32) * d[a].signum() as i32;
            }
        }
        let rotation = rotation_between(&case.start, &case.goal);
        let rotation_steps = (rotation.norm() / s.lattice_step_rad).round().max(1.0) as i32;
        goal[3] = if rotation.norm() > 1e-12 {
            rotation_steps
        } else {
            0
        };
        let (mut lo, mut hi) = ([0; 3], [0; 3]);
        let margin_lo = [0.040, 0.020, 0.020];
        let margin_hi = [0.010, 0.020, 0.020];
        for a in 0..3 {
            let (a0, a1) = (
                case.start.position[a].min(case.goal.position[a]),
                case.start.position[a].max(case.goal.position[a]),
            );
            lo[a] = ((a0 - margin_lo[a] - case.start.position[a]) / steps[a]).floor() as i32;
            hi[a] = ((a1 + margin_hi[a] - case.start.position[a]) / steps[a]).ceil() as i32;
        }
        ReductionLattice {
            case,
            eval,
            steps,
            rotation,
            rotation_steps,
            lo,
            hi,
            goal,
            nodes: HashMap::new(),
            edges: HashMap::new(),
        }
    }

    /// The goal node (the start is `[0; 4]`).
    pub fn goal(&self) -> LatticeNode {
        self.goal
    }

    /// The pose of node `n`.
    pub fn pose(&self, n: LatticeNode) -> Pose {
        let p = self.case.start.position
            + Vector3::new(
                n[0] as f64 * self.steps.x,
                n[1] as f64 * self.steps.y,
                n[2] as f64 * self.steps.z,
            );
        let frac = n[3] as f64 / self.rotation_steps as f64;
        Pose {
            position: p,
            rotation: UnitQuaternion::from_scaled_axis(self.rotation * frac)
                * self.case.start.rotation,
        }
    }

    fn node_data(&mut self, n: LatticeNode) -> Option<NodeData> {
        if let Some(d) = self.nodes.get(&n) {
            return *d;
        }
        let e = self.eval.evaluate(&self.pose(n));
        let held = self.clearance_held(n);
        let d = (e.excess(&self.case.constraints, held) == 0.0).then(|| NodeData {
            peak_muscle: e.peak_muscle(),
            peak_leg: e.peak_leg(),
            clearance: e.clearance,
        });
        self.nodes.insert(n, d);
        d
    }

    /// The clearance (m) node `n` must hold: the declared limit at the start and the goal
    /// (fixed, checked at load), the planning clearance (the limit plus the planning margin,
    /// [`FractureCase::planning_clearance`]) elsewhere.
    fn clearance_held(&self, n: LatticeNode) -> f64 {
        if n == [0; 4] || n == self.goal {
            self.case.constraints.clearance_m
        } else {
            self.case.planning_clearance()
        }
    }

    /// Whether the clearance stays above the case's limit all along the edge between nodes `a`
    /// and `b` (both holding every constraint): samples no more than the case's sample step
    /// apart, each holding the clearance its ends hold (the lesser of [`Self::clearance_held`]:
    /// the planning clearance, or the declared limit on the edges of the start and the goal,
    /// which may lie closer than the margin), and the Lipschitz bound between them proving the
    /// limit itself, refined by bisection
    /// ([`crate::planning::geometry::FractureGeometry::segment_clearance`]). The samples run
    /// from the smaller node to the larger, ending on the nodes' own poses, so the answer is
    /// the same from either end and is computed once.
    fn edge_clear(&mut self, a: (LatticeNode, NodeData), b: (LatticeNode, NodeData)) -> bool {
        let (lo, hi) = if a.0 <= b.0 { (a, b) } else { (b, a) };
        if let Some(&clear) = self.edges.get(&(lo.0, hi.0)) {
            return clear;
        }
        let (pa, pb) = (self.pose(lo.0), self.pose(hi.0));
        let len = self.length_mm(&pa, &pb);
        let samples = ((len * 1e-3 / self.case.planner.sample_step_m).ceil() as usize).max(1);
        let g = &self.case.geometry;
        let required = self.case.constraints.clearance_m;
        let held = self.clearance_held(lo.0).min(self.clearance_held(hi.0));
        let mut prev = (pa, lo.1.clearance);
        let mut clear = true;
        let mut hint = Vector3::zeros();
        for i in 1..=samples {
            let next = if i == samples {
                (pb, hi.1.clearance)
            } else {
                let p = interpolate(&pa, &pb, i as f64 / samples as f64);
                (p, g.clearance_near(&p, &mut hint))
            };
            if next.1 < held
                || g.segment_clearance((&prev.0, prev.1), (&next.0, next.1), required, &mut hint)
                    < required
            {
                clear = false;
                break;
            }
            prev = next;
        }
        self.edges.insert((lo.0, hi.0), clear);
        clear
    }

    fn length_mm(&self, a: &Pose, b: &Pose) -> f64 {
        ((b.position - a.position).norm()
            + self.case.planner.rotation_length_m_per_rad * rotation_between(a, b).norm())
            * 1e3
    }

    /// The node path as a plan, consecutive steps along one coordinate merged into one action.
    pub fn to_plan(&self, nodes: &[LatticeNode]) -> Plan {
        let mut plan = Plan::new(self.case.start);
        let names = ["X", "Y", "Z"];
        let mut k = 0;
        while k + 1 < nodes.len() {
            let dir = |a: &LatticeNode, b: &LatticeNode| -> [i32; 4] {
                [b[0] - a[0], b[1] - a[1], b[2] - a[2], b[3] - a[3]]
            };
            let d = dir(&nodes[k], &nodes[k + 1]);
            let mut m = k + 1;
            while m + 1 < nodes.len() && dir(&nodes[m], &nodes[m + 1]) == d {
                m += 1;
            }
            let axis = d.iter().position(|&x| x != 0).unwrap_or(0);
            let sign = if d[axis] > 0 { "+" } else { "-" };
            let (kind, label) = if axis < 3 {
                (
                    SegmentKind::Translate,
                    format!("A*: translate {sign}{}", names[axis]),
                )
            } else {
                (
                    SegmentKind::Rotate,
                    format!(
                        "A*: rotate {} the goal orientation",
                        if d[3] > 0 { "towards" } else { "away from" }
                    ),
                )
            };
            plan.push(self.pose(nodes[m]), kind, &label);
            k = m;
        }
        // The last node is the goal, exactly up to round-off: land on the goal pose itself.
        if let Some(last) = plan.waypoints.last_mut() {
            if nodes.last() == Some(&self.goal) {
                *last = self.case.goal;
            }
        }
        plan
    }
}

impl Graph for ReductionLattice<'_> {
    type Node = LatticeNode;

    fn neighbours(&mut self, n: LatticeNode, out: &mut Vec<(LatticeNode, f64)>) {
        let Some(da) = self.node_data(n) else {
            return;
        };
        let w = self.case.objectives;
        let pa = self.pose(n);
        for axis in 0..4 {
            for delta in [-1, 1] {
                let mut m = n;
                m[axis] += delta;
                let inside = if axis < 3 {
                    m[axis] >= self.lo[axis] && m[axis] <= self.hi[axis]
                } else {
                    m[3] >= 0 && m[3] <= self.rotation_steps && self.rotation.norm() > 1e-12
                };
                if !inside {
                    continue;
                }
                let Some(db) = self.node_data(m) else {
                    continue;
                };
                if !self.edge_clear((n, da), (m, db)) {
                    continue;
                }
                let len = self.length_mm(&pa, &self.pose(m));
                let cost = len
                    * (w.path_length_per_mm
                        + w.peak_muscle_force_per_n * 0.5 * (da.peak_muscle + db.peak_muscle)
                        + w.peak_rod_force_per_n * 0.5 * (da.peak_leg + db.peak_leg));
                out.push((m, cost));
            }
        }
    }

    fn heuristic(&self, n: LatticeNode) -> f64 {
        let p = self.pose(n);
        self.case.objectives.path_length_per_mm * self.length_mm(&p, &self.case.goal)
    }
}

/// Plan with A*; the plan, or why none was found.
pub fn plan_astar(case: &FractureCase, progress: impl FnMut(usize)) -> Result<Plan, String> {
    let eval = PoseEvaluator::new(case);
    let mut lattice = ReductionLattice::new(case, &eval);
    let goal = lattice.goal();
    match astar(
        &mut lattice,
        [0; 4],
        goal,
        case.planner.max_expansions,
        progress,
    ) {
        Ok((nodes, _)) => Ok(lattice.to_plan(&nodes)),
        Err(SearchFailure::Exhausted { expanded }) => Err(format!(
            "A*: no lattice path satisfies the constraints ({expanded} nodes expanded)"
        )),
        Err(SearchFailure::Budget { expanded }) => Err(format!(
            "A*: node budget planner.max_expansions exhausted ({expanded} nodes expanded)"
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 5 x 5 grid, 4-connected, unit moves cost 1 except a hand-set expensive column x = 2
    /// (cost 10 to enter) with one cheap gap at y = 4: the optimum from (0, 0) to (4, 0) detours
    /// through the gap, cost 12 (4 up, 4 across, 4 down), against 13 through the wall.
    struct Grid {
        expanded: usize,
    }

    impl Graph for Grid {
        type Node = (i32, i32);
        fn neighbours(&mut self, n: (i32, i32), out: &mut Vec<((i32, i32), f64)>) {
            self.expanded += 1;
            for (dx, dy) in [(1, 0), (-1, 0), (0, 1), (0, -1)] {
                let m = (n.0 + dx, n.1 + dy);
                if (0..5).contains(&m.0) && (0..5).contains(&m.1) {
                    let cost = if m.0 == 2 && m.1 != 4 { 10.0 } else { 1.0 };
                    out.push((m, cost));
                }
            }
        }
        fn heuristic(&self, n: (i32, i32)) -> f64 {
            // Manhattan distance: every move costs at least 1.
            ((4 - n.0).abs() + n.1.abs()) as f64
        }
    }

    #[test]
    fn finds_the_known_optimum_on_a_small_lattice() {
        let mut g = Grid { expanded: 0 };
        let (path, cost) = astar(&mut g, (0, 0), (4, 0), 1000, |_| {}).expect("path");
        assert_eq!(cost, 12.0);
        assert_eq!(path.first(), Some(&(0, 0)));
        assert_eq!(path.last(), Some(&(4, 0)));
        assert!(path.contains(&(2, 4)), "{path:?}");
        assert_eq!(path.len(), 13);
        // Exhaustive check of the optimum: Dijkstra (zero heuristic) agrees.
        struct Dijkstra(Grid);
        impl Graph for Dijkstra {
            type Node = (i32, i32);
            fn neighbours(&mut self, n: (i32, i32), out: &mut Vec<((i32, i32), f64)>) {
                self.0.neighbours(n, out)
            }
            fn heuristic(&self, _: (i32, i32)) -> f64 {
                0.0
            }
        }
        let mut d = Dijkstra(Grid { expanded: 0 });
        let (_, c) = astar(&mut d, (0, 0), (4, 0), 1000, |_| {}).expect("path");
        assert_eq!(c, 12.0);
        // The admissible heuristic expands no more nodes than Dijkstra.
        assert!(g.expanded <= d.0.expanded);
    }

    #[test]
    fn budget_and_exhaustion_are_reported() {
        let mut g = Grid { expanded: 0 };
        assert_eq!(
            astar(&mut g, (0, 0), (4, 0), 2, |_| {}),
            Err(SearchFailure::Budget { expanded: 3 })
        );
        // An unreachable goal: every node expanded.
        let mut g = Grid { expanded: 0 };
        assert_eq!(
            astar(&mut g, (0, 0), (9, 9), 1000, |_| {}),
            Err(SearchFailure::Exhausted { expanded: 25 })
        );
    }
}
