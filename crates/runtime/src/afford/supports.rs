//! The support forest of a scene (what stands on what) indexed for the two questions the
//! binding search asks of a main's chain of supports: is `s` under the main, and which object
//! is `k` supports down. Both are answered without walking the chain, so a tower of 10^5
//! objects costs the same per query as a table with a cup on it.

use crate::scene::{ObjectIndex, Scene};

/// An Euler tour of the support forest: an object's subtree (everything resting on it, directly
/// or not) is the range `entry..exit` of entry times.
#[derive(Clone, Debug, Default)]
pub(super) struct SupportForest {
    /// Supports under each object (0 for a root).
    depth: Vec<u32>,
    /// When the tour enters each object; `exit` is after its whole subtree.
    entry: Vec<u32>,
    exit: Vec<u32>,
    /// `level[d]`: the objects of depth `d` with their entry times, in entry order.
    level: Vec<Vec<(u32, ObjectIndex)>>,
}

impl SupportForest {
    pub(super) fn new(scene: &Scene) -> SupportForest {
        let n = scene.len();
        let mut forest = SupportForest {
            depth: vec![0; n],
            entry: vec![0; n],
            exit: vec![0; n],
            level: Vec::new(),
        };
        let mut time = 0u32;
        // Iterative: a tower may be deeper than the thread's stack allows.
        let mut stack: Vec<(ObjectIndex, usize)> = Vec::new();
        for &root in scene.resting_on(ObjectIndex::WORLD) {
            forest.enter(root, 0, &mut time);
            stack.push((root, 0));
            while let Some((o, next)) = stack.last_mut() {
                let (o, i) = (*o, *next);
                match scene.resting_on(o).get(i) {
                    Some(&child) => {
                        *next += 1;
                        forest.enter(child, forest.depth[o.get()] + 1, &mut time);
                        stack.push((child, 0));
                    }
                    None => {
                        forest.exit[o.get()] = time;
                        stack.pop();
                    }
                }
            }
        }
        forest
    }

    fn enter(&mut self, o: ObjectIndex, depth: u32, time: &mut u32) {
        self.depth[o.get()] = depth;
        self.entry[o.get()] = *time;
        let d = depth as usize;
        if self.level.len() <= d {
            self.level.resize_with(d + 1, Vec::new);
        }
        self.level[d].push((*time, o));
        *time += 1;
    }

    /// How many supports `o` has under it (the length of its chain).
    pub(super) fn depth(&self, o: ObjectIndex) -> usize {
        self.depth.get(o.get()).map_or(0, |&d| d as usize)
    }

    /// Whether `s` is one of the supports under `o` (directly or not).
    pub(super) fn is_under(&self, s: ObjectIndex, o: ObjectIndex) -> bool {
        if s.is_world() || o.is_world() || s == o {
            return false;
        }
        let (s, o) = (s.get(), o.get());
        self.entry[s] < self.entry[o] && self.exit[o] <= self.exit[s]
    }

    /// The support `k + 1` levels under `o` (`k = 0`: what `o` stands on), if `o` has that many.
    pub(super) fn support_below(&self, o: ObjectIndex, k: usize) -> Option<ObjectIndex> {
        let d = self.depth(o).checked_sub(k + 1)?;
        // The last object of that depth the tour entered before `o` is the one `o` is on.
        let level = &self.level[d];
        let entry = self.entry[o.get()];
        let i = level.partition_point(|&(t, _)| t < entry).checked_sub(1)?;
        Some(level[i].1)
    }
}

#[cfg(test)]
mod tests {
    use super::SupportForest;
    use crate::scene::{ObjectIndex, Scene};

    /// A forest with towers and crowded supports: object `i` rests on `on[i]` (or nothing).
    fn scene(on: &[Option<usize>]) -> Scene {
        let objects: Vec<String> = on
            .iter()
            .enumerate()
            .map(|(i, s)| match s {
                Some(s) => format!("{{\"id\": \"o{i}\", \"on\": \"o{s}\"}}"),
                None => format!("{{\"id\": \"o{i}\"}}"),
            })
            .collect();
        let text = format!(
            "{{\"name\": \"forest\", \"objects\": [{}]}}",
            objects.join(", ")
        );
        Scene::from_json_str(&text, "forest.json").expect("a valid forest")
    }

    /// The chain of supports under `o`, walked one support at a time.
    fn chain(scene: &Scene, o: ObjectIndex) -> Vec<ObjectIndex> {
        std::iter::successors(scene.support_of(o), |&s| scene.support_of(s)).collect()
    }

    #[test]
    fn the_index_answers_as_a_walk_down_the_chain_does() {
        // Supports may come after what rests on them in the file: o0 rests on o5.
        let mut on: Vec<Option<usize>> = vec![Some(5), None, Some(1), Some(2), Some(2), None];
        let mut state = 7u64;
        for i in 6..200 {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let pick = (state >> 33) as usize;
            // Mostly on the previous object (towers), sometimes on any earlier one.
            on.push(Some(if pick.is_multiple_of(4) {
                pick % i
            } else {
                i - 1
            }));
        }
        let scene = scene(&on);
        let forest = SupportForest::new(&scene);
        for o in scene.indices() {
            let walked = chain(&scene, o);
            assert_eq!(forest.depth(o), walked.len());
            for (k, &s) in walked.iter().enumerate() {
                assert_eq!(forest.support_below(o, k), Some(s), "{k} under {o:?}");
            }
            assert_eq!(forest.support_below(o, walked.len()), None);
            for s in scene.indices() {
                assert_eq!(
                    forest.is_under(s, o),
                    walked.contains(&s),
                    "{s:?} under {o:?}"
                );
            }
            // The world is under nothing and has nothing under it.
            assert!(!forest.is_under(ObjectIndex::WORLD, o));
            assert!(!forest.is_under(o, ObjectIndex::WORLD));
        }
    }
}
