//! A saddle network's topology as a directed graph (`docs/reference.md` §8.1): saddle `j → i`
//! means `j` hands over to `i`. A saddle with several successors is a branch, one with several
//! predecessors a merge; the start is saddle 0. The chain and the cycle ([`super::Topology`])
//! are two such graphs, kept under their own names so that their numbers stay the script's.

use alloc::boxed::Box;
use alloc::vec;
use alloc::vec::Vec;

use crate::error::{Error, Result};
use crate::weights::ensure_kernel_count;

/// A directed graph of `K` saddles, checked when built: no edge from a saddle to itself, no
/// repeated edge, every saddle reachable from saddle 0.
#[derive(Debug, Clone, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(try_from = "GraphData", into = "GraphData"))]
pub struct Graph(Box<Lists>);

/// A [`Graph`]'s lists (boxed, so that an [`super::Smp`] stays small).
#[derive(Debug, Clone, PartialEq, Eq)]
struct Lists {
    kernels: usize,
    /// The edges `(from, to)` as given.
    edges: Vec<(usize, usize)>,
    /// Saddle `i`'s successors are `successors[successor_start[i]..successor_start[i + 1]]`,
    /// in the order the edges were given.
    successor_start: Vec<usize>,
    successors: Vec<usize>,
    /// The same for predecessors.
    predecessor_start: Vec<usize>,
    predecessors: Vec<usize>,
}

/// A [`Graph`]'s plain form (what the `serde` feature reads and writes).
#[derive(Debug, Clone, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct GraphData {
    /// `K`.
    pub saddles: usize,
    /// The edges `[from, to]`, 0-based.
    pub edges: Vec<(usize, usize)>,
}

impl TryFrom<GraphData> for Graph {
    type Error = Error;

    fn try_from(data: GraphData) -> Result<Self> {
        Self::new(data.saddles, data.edges)
    }
}

impl From<Graph> for GraphData {
    fn from(graph: Graph) -> Self {
        Self {
            saddles: graph.0.kernels,
            edges: graph.0.edges,
        }
    }
}

/// Row starts and entries of a compressed list: `groups[start[i]..start[i + 1]]` for key `i`.
fn compressed(
    kernels: usize,
    pairs: impl Iterator<Item = (usize, usize)> + Clone,
) -> (Vec<usize>, Vec<usize>) {
    let mut start = vec![0; kernels + 1];
    for (key, _) in pairs.clone() {
        start[key + 1] += 1;
    }
    for i in 0..kernels {
        start[i + 1] += start[i];
    }
    let mut fill = start.clone();
    let mut entries = vec![0; start[kernels]];
    for (key, value) in pairs {
        entries[fill[key]] = value;
        fill[key] += 1;
    }
    (start, entries)
}

impl Graph {
    /// The graph of `kernels` saddles with `edges` (`(from, to)`, 0-based).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for `K` out of range, an edge naming a saddle `≥ K` or
    /// repeated; [`Error::InvalidSaddle`] for an edge from a saddle to itself (naming it) or a
    /// saddle that no route from saddle 0 reaches (naming the first).
    pub fn new(kernels: usize, edges: Vec<(usize, usize)>) -> Result<Self> {
        ensure_kernel_count(kernels)?;
        for (n, &(from, to)) in edges.iter().enumerate() {
            if from >= kernels || to >= kernels {
                return Err(Error::InvalidParameter {
                    name: "edge",
                    reason: "an edge names a saddle beyond the network's K",
                });
            }
            if from == to {
                return Err(Error::InvalidSaddle {
                    saddle: from,
                    reason: "an edge from a saddle to itself (a saddle cannot hand over to itself)",
                });
            }
            if edges[..n].contains(&(from, to)) {
                return Err(Error::InvalidParameter {
                    name: "edge",
                    reason: "an edge is given twice",
                });
            }
        }
        let (successor_start, successors) = compressed(kernels, edges.iter().copied());
        let (predecessor_start, predecessors) =
            compressed(kernels, edges.iter().map(|&(from, to)| (to, from)));
        let graph = Self(Box::new(Lists {
            kernels,
            edges,
            successor_start,
            successors,
            predecessor_start,
            predecessors,
        }));
        if let Some(saddle) = graph.unreachable() {
            return Err(Error::InvalidSaddle {
                saddle,
                reason: "no route from the start (saddle 0) reaches this saddle",
            });
        }
        Ok(graph)
    }

    /// The paper's chain `0 → 1 → … → K − 1` as a graph.
    ///
    /// # Errors
    /// As [`Graph::new`].
    pub fn chain(kernels: usize) -> Result<Self> {
        Self::new(kernels, (1..kernels).map(|i| (i - 1, i)).collect())
    }

    /// The first saddle that no route from saddle 0 reaches, if any.
    fn unreachable(&self) -> Option<usize> {
        let mut seen = vec![false; self.0.kernels];
        let mut stack = vec![0];
        seen[0] = true;
        while let Some(i) = stack.pop() {
            for &j in self.successors(i) {
                if !seen[j] {
                    seen[j] = true;
                    stack.push(j);
                }
            }
        }
        seen.iter().position(|s| !s)
    }

    /// `K`.
    #[must_use]
    pub fn kernels(&self) -> usize {
        self.0.kernels
    }

    /// The edges `(from, to)`, as given.
    #[must_use]
    pub fn edges(&self) -> &[(usize, usize)] {
        &self.0.edges
    }

    /// The saddles `i` hands over to (empty for a sink or `i ≥ K`).
    #[must_use]
    pub fn successors(&self, i: usize) -> &[usize] {
        slice(&self.0.successor_start, &self.0.successors, i)
    }

    /// The saddles that hand over to `i` (empty for saddle 0 of an open graph or `i ≥ K`).
    #[must_use]
    pub fn predecessors(&self, i: usize) -> &[usize] {
        slice(&self.0.predecessor_start, &self.0.predecessors, i)
    }

    /// Whether `from → to` is an edge.
    #[must_use]
    pub fn hands_over(&self, from: usize, to: usize) -> bool {
        self.successors(from).contains(&to)
    }

    /// Whether `route` is a walk along the graph's edges from saddle 0 (at least one saddle).
    #[must_use]
    pub fn is_route(&self, route: &[usize]) -> bool {
        route.first() == Some(&0) && route.windows(2).all(|w| self.hands_over(w[0], w[1]))
    }

    /// Every walk from saddle 0 to a saddle with no successor that visits no saddle twice, in
    /// the edges' order, at most `limit` of them; none for a network that only cycles.
    #[must_use]
    pub fn end_routes(&self, limit: usize) -> Vec<Vec<usize>> {
        let mut routes = Vec::new();
        let mut stack = vec![vec![0]];
        while let Some(walk) = stack.pop() {
            if routes.len() >= limit {
                break;
            }
            let Some(&last) = walk.last() else { continue };
            let next = self.successors(last);
            if next.is_empty() {
                routes.push(walk);
                continue;
            }
            for &n in next.iter().rev() {
                if !walk.contains(&n) {
                    let mut longer = walk.clone();
                    longer.push(n);
                    stack.push(longer);
                }
            }
        }
        routes
    }

    /// Whether no walk comes back to a saddle it left (the graph has no cycle).
    #[must_use]
    pub fn is_acyclic(&self) -> bool {
        // Kahn's order: repeatedly take a saddle no remaining saddle hands over to.
        let k = self.kernels();
        let mut incoming: Vec<usize> = (0..k).map(|i| self.predecessors(i).len()).collect();
        let mut ready: Vec<usize> = (0..k).filter(|&i| incoming[i] == 0).collect();
        let mut taken = 0;
        while let Some(j) = ready.pop() {
            taken += 1;
            for &i in self.successors(j) {
                incoming[i] -= 1;
                if incoming[i] == 0 {
                    ready.push(i);
                }
            }
        }
        taken == k
    }
}

fn slice<'a>(start: &[usize], entries: &'a [usize], i: usize) -> &'a [usize] {
    match (start.get(i), start.get(i + 1)) {
        (Some(&a), Some(&b)) => entries.get(a..b).unwrap_or(&[]),
        _ => &[],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_graphs_are_refused_naming_the_saddle() {
        assert!(matches!(
            Graph::new(3, vec![(0, 1), (1, 1)]),
            Err(Error::InvalidSaddle { saddle: 1, .. })
        ));
        assert!(matches!(
            Graph::new(4, vec![(0, 1), (1, 2)]),
            Err(Error::InvalidSaddle { saddle: 3, .. })
        ));
        assert!(
            Graph::new(3, vec![(0, 1), (1, 3)]).is_err(),
            "saddle 3 of 3"
        );
        assert!(
            Graph::new(3, vec![(0, 1), (0, 1), (1, 2)]).is_err(),
            "repeated"
        );
    }

    #[test]
    fn successors_and_predecessors_of_a_branch_and_merge() {
        // The decision experiment's network: 0 → {1, 2} → 3 → 0.
        let g = Graph::new(4, vec![(0, 1), (0, 2), (1, 3), (2, 3), (3, 0)]).expect("valid");
        assert_eq!(g.successors(0), &[1, 2]);
        assert_eq!(g.predecessors(3), &[1, 2]);
        assert_eq!(g.predecessors(0), &[3]);
        assert!(g.is_route(&[0, 2, 3, 0, 1]));
        assert!(!g.is_route(&[0, 3]));
        assert!(!g.is_route(&[1, 3]));
        assert_eq!(g.successors(9), &[] as &[usize]);
    }
}
