//! Layer 2: the subgraphs of the touch graph around an object (Fig. 4 of the paper).

use crate::scene::{ObjectIndex, Scene};
use secc_model::ontology::Topology;

/// One subgraph around an object: its case, and the neighbour that makes it (none for single).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Subgraph {
    /// The case.
    pub topology: Topology,
    /// The touching non-support neighbour of this subgraph; `None` for [`Topology::Single`].
    pub neighbour: Option<ObjectIndex>,
}

/// The subgraphs around `object`, one per touching non-support neighbour (in index order):
/// `neighbour` if that neighbour also touches the object's support, `tower` if it does not; a
/// single `single` subgraph when the object touches nothing but its support. The graph is read
/// as induced: a missing neighbour–support edge means they do not touch.
///
/// A root stands on the world, and what rests on a root rests on the ground, not in a tower on
/// it: those objects are left out of a root's subgraphs (so a table holding cups is `single`,
/// and can be placed on). Its side contacts still count: another root touching it is a
/// `neighbour` (both touch the world), anything else a `tower`.
pub fn subgraphs(scene: &Scene, object: ObjectIndex) -> impl Iterator<Item = Subgraph> + '_ {
    let support = scene.ground(object);
    let root = scene.is_root(object);
    // A root's side contacts are its neighbours that do not rest on it: read them directly,
    // since a floor may hold thousands of tables.
    let near = if root {
        scene.side_contacts(object)
    } else {
        scene.neighbours(object)
    };
    let mut others = near
        .iter()
        .copied()
        .filter(move |&n| Some(n) != support)
        .peekable();
    let single = others.peek().is_none().then_some(Subgraph {
        topology: Topology::Single,
        neighbour: None,
    });
    let cases = others.map(move |n| Subgraph {
        topology: if support.is_some_and(|s| scene.touching(n, s)) {
            Topology::Neighbour
        } else {
            Topology::Tower
        },
        neighbour: Some(n),
    });
    single.into_iter().chain(cases)
}
