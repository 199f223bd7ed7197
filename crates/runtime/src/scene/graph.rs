//! The touch graph: one node per object, an edge per contact, supports with their direction.

use petgraph::graph::{DiGraph, NodeIndex};

use super::ObjectIndex;

/// The kind of a contact edge.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Contact {
    /// The edge's source rests on its target (the target is the source's support).
    Support,
    /// A side contact; its direction carries no meaning (the pair as written in the file).
    Side,
}

/// The touch graph of a scene.
///
/// The petgraph graph ([`TouchGraph::petgraph`]) is for graph algorithms: node `i` is object
/// `i`, support edges point from an object to its support. The queries the engine runs on every
/// candidate read sorted adjacency arrays built once here instead, so that they cost no
/// allocation and do not depend on petgraph's (insertion-ordered) edge lists.
#[derive(Clone, Debug)]
pub struct TouchGraph {
    graph: DiGraph<ObjectIndex, Contact, u32>,
    support: Vec<Option<ObjectIndex>>,
    /// `neighbours[start[i]..start[i + 1]]` touch object `i`, sorted.
    touch_start: Vec<u32>,
    touch: Vec<ObjectIndex>,
    /// `resting[rest_start[i]..rest_start[i + 1]]` rest on object `i`, sorted.
    rest_start: Vec<u32>,
    resting: Vec<ObjectIndex>,
    /// `sides[side_start[i]..side_start[i + 1]]` touch object `i` sideways, sorted.
    side_start: Vec<u32>,
    sides: Vec<ObjectIndex>,
}

impl TouchGraph {
    /// Builds the graph from validated parts: `supports[i]` is what object `i` rests on,
    /// `contacts` are side contacts (no self-contacts, no duplicates, none repeating a support).
    pub(crate) fn new(
        len: usize,
        supports: &[Option<ObjectIndex>],
        contacts: &[(ObjectIndex, ObjectIndex)],
    ) -> TouchGraph {
        let mut graph = DiGraph::with_capacity(len, len + contacts.len());
        for i in 0..len as u32 {
            graph.add_node(ObjectIndex(i));
        }
        let mut touch_pairs = Vec::with_capacity(2 * (len + contacts.len()));
        let mut side_pairs = Vec::with_capacity(2 * contacts.len());
        let mut rest_pairs = Vec::with_capacity(len);
        for (i, support) in supports.iter().enumerate() {
            if let Some(s) = *support {
                let o = ObjectIndex(i as u32);
                graph.add_edge(NodeIndex::new(i), NodeIndex::new(s.get()), Contact::Support);
                touch_pairs.extend([(o, s), (s, o)]);
                rest_pairs.push((s, o));
            }
        }
        for &(a, b) in contacts {
            graph.add_edge(
                NodeIndex::new(a.get()),
                NodeIndex::new(b.get()),
                Contact::Side,
            );
            touch_pairs.extend([(a, b), (b, a)]);
            side_pairs.extend([(a, b), (b, a)]);
        }
        let (touch_start, touch) = adjacency(len, touch_pairs);
        let (rest_start, resting) = adjacency(len, rest_pairs);
        let (side_start, sides) = adjacency(len, side_pairs);
        TouchGraph {
            graph,
            support: supports.to_vec(),
            touch_start,
            touch,
            rest_start,
            resting,
            side_start,
            sides,
        }
    }

    /// The petgraph graph: node `i` holds `ObjectIndex(i)`; support edges point to the support.
    pub fn petgraph(&self) -> &DiGraph<ObjectIndex, Contact, u32> {
        &self.graph
    }

    /// What `object` rests on.
    pub fn support_of(&self, object: ObjectIndex) -> Option<ObjectIndex> {
        self.support[object.get()]
    }

    /// The objects resting on `object`, sorted.
    pub fn resting_on(&self, object: ObjectIndex) -> &[ObjectIndex] {
        slice(&self.rest_start, &self.resting, object)
    }

    /// The objects touching `object` sideways (neither its support nor resting on it), sorted.
    pub fn side_contacts(&self, object: ObjectIndex) -> &[ObjectIndex] {
        slice(&self.side_start, &self.sides, object)
    }

    /// The objects touching `object`, sorted.
    pub fn neighbours(&self, object: ObjectIndex) -> &[ObjectIndex] {
        slice(&self.touch_start, &self.touch, object)
    }

    /// Whether `a` and `b` touch: a support (checked first, it is the common case), else a
    /// binary search in the shorter adjacency list.
    pub fn touching(&self, a: ObjectIndex, b: ObjectIndex) -> bool {
        if self.support_of(a) == Some(b) || self.support_of(b) == Some(a) {
            return true;
        }
        let (na, nb) = (self.neighbours(a), self.neighbours(b));
        if na.len() <= nb.len() {
            na.binary_search(&b).is_ok()
        } else {
            nb.binary_search(&a).is_ok()
        }
    }
}

/// Sorted adjacency arrays (CSR) from `(from, to)` pairs.
fn adjacency(
    len: usize,
    mut pairs: Vec<(ObjectIndex, ObjectIndex)>,
) -> (Vec<u32>, Vec<ObjectIndex>) {
    pairs.sort_unstable();
    let mut start = vec![0u32; len + 1];
    for &(from, _) in &pairs {
        start[from.get() + 1] += 1;
    }
    for i in 0..len {
        start[i + 1] += start[i];
    }
    (start, pairs.into_iter().map(|(_, to)| to).collect())
}

fn slice<'a>(start: &[u32], items: &'a [ObjectIndex], object: ObjectIndex) -> &'a [ObjectIndex] {
    let i = object.get();
    &items[start[i] as usize..start[i + 1] as usize]
}
