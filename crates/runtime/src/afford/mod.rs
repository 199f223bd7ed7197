//! The affordance engine: matches a scene against the ontology for a main object (layers 1 and
//! 2, knowledge) and explains every verdict.
//!
//! The engine knows roles, relations, topologies and constraints, never action names:
//!
//! - **Roles.** Robot roles (hand, tool) are never bound to scene objects, nor are roles every
//!   SEC row of which starts with `A` (created by the action). `support(r)` is what `r`'s object
//!   rests on; if it rests on nothing, the binding fails.
//! - **Binding.** The main is given; primary and secondary are used as given when the query has
//!   them. Other roles take candidates from the main's neighbourhood, led by the constraints
//!   (`primary == support(main)` gives exactly one candidate, `main == support(load)` the objects
//!   resting on the main, a T row the objects touching a bound one, ...). Distinct roles bind
//!   distinct objects unless a `==` constraint joins them. The first binding that passes wins.
//! - **Layer 1.** The first cell of every SEC row between two bound roles (T touching, N not,
//!   A skipped) and every `require` constraint.
//! - **Layer 2.** Every topology rule: each subgraph around the object must be permitted (see
//!   [`topology::subgraphs`]).
//! - **Knowledge.** A need on an object with an `attributes` list is satisfied or denied by it;
//!   on an object without one it is unknown, and any unknown need makes the verdict unknown
//!   (Table 2's "n"), whatever layers 1–2 say (the verdict still tells what they found).
//!
//! [`Engine::new`] prepares every action once per ontology; queries then cost microseconds.

pub mod cases;
mod error;
mod prepare;
mod search;
mod supports;
mod table;
pub mod topology;
mod verdict;

use crate::scene::{ObjectIndex, Scene};
use secc_model::loc::Loc;
use secc_model::ontology::{ActionId, Ontology, RoleId};

pub use error::AffordError;
pub use prepare::MAX_BOUND;
pub use table::table;
pub use verdict::{
    ActionVerdict, AffordReport, Binding, BoundPrimitive, Denial, Detail, MissingKnowledge,
    Outcome, ReportJson, Stage, VerdictJson, VerdictKind,
};

use prepare::{Prepared, QueryRoles};
use search::Search;
pub use search::{SEARCH_LIMIT, SceneFacts};

/// What to ask: the main object, and optionally the primary and secondary ones (object ids).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Query {
    /// The main object's id.
    pub main: String,
    /// The primary object's id: used by every action that has a primary.
    pub primary: Option<String>,
    /// The secondary object's id: used by every action that has a secondary.
    pub secondary: Option<String>,
}

impl Query {
    /// A query for a main object alone.
    pub fn main(id: impl Into<String>) -> Query {
        Query {
            main: id.into(),
            ..Query::default()
        }
    }

    /// The same query with a primary object.
    pub fn with_primary(mut self, id: impl Into<String>) -> Query {
        self.primary = Some(id.into());
        self
    }

    /// The same query with a secondary object.
    pub fn with_secondary(mut self, id: impl Into<String>) -> Query {
        self.secondary = Some(id.into());
        self
    }
}

/// An ontology prepared for matching: build once, query many scenes.
#[derive(Debug)]
pub struct Engine<'o> {
    ontology: &'o Ontology,
    roles: QueryRoles,
    actions: Vec<Prepared>,
    /// Skip subtrees of the binding search that cannot beat the best binding so far (off only
    /// in the test that checks it changes no verdict).
    prune: bool,
}

/// A query resolved against a scene: its objects.
#[derive(Clone, Copy, Debug)]
struct Resolved {
    given: [Option<ObjectIndex>; 3],
    /// Bit 0: primary given, bit 1: secondary given.
    mask: usize,
}

impl<'o> Engine<'o> {
    /// Prepares every action of an ontology.
    pub fn new(ontology: &'o Ontology) -> Result<Engine<'o>, AffordError> {
        let roles = QueryRoles::find(ontology)?;
        let actions = ontology
            .actions
            .iter()
            .map(|a| prepare::prepare(ontology, a, roles))
            .collect::<Result<_, _>>()?;
        Ok(Engine {
            ontology,
            roles,
            actions,
            prune: true,
        })
    }

    /// The ontology.
    pub fn ontology(&self) -> &'o Ontology {
        self.ontology
    }

    /// Checks that every attribute in the scene is a property of the ontology (a misspelt one
    /// would otherwise read as "known absent").
    pub fn check_scene(&self, scene: &Scene) -> Result<(), AffordError> {
        let mut names: Vec<&str> = self
            .ontology
            .properties
            .iter()
            .map(|p| p.name.as_ref())
            .collect();
        names.sort_unstable();
        for (i, object) in scene.objects().iter().enumerate() {
            for (j, attribute) in object.attributes.iter().flatten().enumerate() {
                if names.binary_search(&attribute.name.as_str()).is_ok() {
                    continue;
                }
                let help = unknown_help(&attribute.name, &names, "properties");
                return Err(AffordError::UnknownAttribute {
                    at: Box::new(
                        scene_loc(scene, attribute.at)
                            .with_path(format!("objects[{i}].attributes[{j}]")),
                    ),
                    attribute: attribute.name.clone(),
                    help,
                });
            }
        }
        let mut tools: Vec<&str> = self
            .ontology
            .tools
            .iter()
            .map(|t| t.name.as_ref())
            .collect();
        tools.sort_unstable();
        for (i, tool) in scene.tools().into_iter().flatten().enumerate() {
            if tools.binary_search(&tool.name.as_str()).is_ok() {
                continue;
            }
            let help = unknown_help(&tool.name, &tools, "tools");
            return Err(AffordError::UnknownTool {
                at: Box::new(scene_loc(scene, tool.at).with_path(format!("tools[{i}]"))),
                tool: tool.name.clone(),
                help,
            });
        }
        Ok(())
    }

    /// Every action's verdict for a query, in ontology order.
    pub fn afford<'a>(
        &self,
        scene: &'a Scene,
        query: &Query,
    ) -> Result<Vec<ActionVerdict<'a>>, AffordError>
    where
        'o: 'a,
    {
        self.check_scene(scene)?;
        let resolved = self.resolve(scene, query)?;
        let facts = SceneFacts::new(self.ontology, scene);
        Ok(self.verdicts(scene, resolved, &facts))
    }

    /// One action's verdict for a query.
    pub fn afford_one<'a>(
        &self,
        scene: &'a Scene,
        query: &Query,
        action: ActionId,
    ) -> Result<ActionVerdict<'a>, AffordError>
    where
        'o: 'a,
    {
        let index = action.0 as usize;
        if index >= self.actions.len() {
            return Err(AffordError::UnknownAction {
                index: action.0,
                count: self.actions.len(),
            });
        }
        self.check_scene(scene)?;
        let resolved = self.resolve(scene, query)?;
        let facts = SceneFacts::new(self.ontology, scene);
        Ok(self.verdict(scene, index, resolved, &facts))
    }

    /// The report for a query: the scene, the query's objects and every verdict.
    pub fn report<'a>(
        &self,
        scene: &'a Scene,
        query: &Query,
    ) -> Result<AffordReport<'a>, AffordError>
    where
        'o: 'a,
    {
        let verdicts = self.afford(scene, query)?;
        let id = |o: Option<ObjectIndex>| o.map(|o| scene.id(o));
        let resolved = self.resolve(scene, query)?;
        Ok(AffordReport {
            scene: scene.name(),
            main: id(resolved.given[0]).unwrap_or_default(),
            primary: id(resolved.given[1]),
            secondary: id(resolved.given[2]),
            verdicts,
        })
    }

    /// A report for every object of the scene as main (`secc afford --all`), lazily, in file
    /// order. The scene's attributes are checked once, up front.
    pub fn afford_all_mains<'e, 'a>(
        &'e self,
        scene: &'a Scene,
    ) -> Result<impl Iterator<Item = AffordReport<'a>> + use<'e, 'a, 'o>, AffordError>
    where
        'o: 'a,
    {
        let facts = self.facts(scene)?;
        Ok(scene
            .indices()
            .map(move |main| self.report_main(scene, &facts, main)))
    }

    /// What every query on `scene` shares, checked and computed once: pass it to
    /// [`Engine::report_main`] (from any thread).
    pub fn facts(&self, scene: &Scene) -> Result<SceneFacts, AffordError> {
        self.check_scene(scene)?;
        Ok(SceneFacts::new(self.ontology, scene))
    }

    /// The report with `main` as the main object and nothing else given (one entry of
    /// [`Engine::afford_all_mains`]); `facts` must come from [`Engine::facts`] on this scene.
    pub fn report_main<'a>(
        &self,
        scene: &'a Scene,
        facts: &SceneFacts,
        main: ObjectIndex,
    ) -> AffordReport<'a>
    where
        'o: 'a,
    {
        let resolved = Resolved {
            given: [Some(main), None, None],
            mask: 0,
        };
        AffordReport {
            scene: scene.name(),
            main: scene.id(main),
            primary: None,
            secondary: None,
            verdicts: self.verdicts(scene, resolved, facts),
        }
    }

    fn verdicts<'a>(
        &self,
        scene: &'a Scene,
        resolved: Resolved,
        facts: &SceneFacts,
    ) -> Vec<ActionVerdict<'a>>
    where
        'o: 'a,
    {
        (0..self.actions.len())
            .map(|i| self.verdict(scene, i, resolved, facts))
            .collect()
    }

    fn verdict<'a>(
        &self,
        scene: &'a Scene,
        index: usize,
        resolved: Resolved,
        facts: &SceneFacts,
    ) -> ActionVerdict<'a>
    where
        'o: 'a,
    {
        let action = &self.ontology.actions[index];
        let prepared = &self.actions[index];
        let steps = &prepared.plans[resolved.mask];
        let (outcome, tried) = Search::new(
            self.ontology,
            scene,
            action,
            prepared,
            steps,
            resolved.given,
            facts,
        )
        .pruning(self.prune)
        .run();
        ActionVerdict::new(self.ontology, scene, action, outcome, tried)
    }

    fn resolve(&self, scene: &Scene, query: &Query) -> Result<Resolved, AffordError> {
        let find = |role: &'static str, id: &str| {
            scene.index(id).ok_or_else(|| AffordError::UnknownObject {
                scene: scene.name().to_string(),
                role,
                id: id.to_string(),
                help: secc_model::suggest::help_or(
                    id,
                    scene.objects().iter().map(|o| o.id.as_str()),
                    || format!("the scene's objects are listed in `{}`", scene.file()),
                ),
            })
        };
        let main = find("main", &query.main)?;
        let optional = |role: &'static str,
                        id: &Option<String>,
                        declared: Option<RoleId>|
         -> Result<Option<ObjectIndex>, AffordError> {
            let Some(id) = id else { return Ok(None) };
            if declared.is_none() {
                return Err(AffordError::UnknownQueryRole { role });
            }
            find(role, id).map(Some)
        };
        let primary = optional("primary", &query.primary, self.roles.primary)?;
        let secondary = optional("secondary", &query.secondary, self.roles.secondary)?;
        let named = [
            ("main", Some(main)),
            ("primary", primary),
            ("secondary", secondary),
        ];
        for (i, &(first, a)) in named.iter().enumerate() {
            for &(second, b) in &named[i + 1..] {
                if let (Some(a), Some(b)) = (a, b) {
                    if a == b {
                        return Err(AffordError::SameObject {
                            id: scene.id(a).to_string(),
                            first,
                            second,
                        });
                    }
                }
            }
        }
        Ok(Resolved {
            given: [Some(main), primary, secondary],
            mask: usize::from(primary.is_some()) | (usize::from(secondary.is_some()) << 1),
        })
    }
}

/// Where a value of the scene file is, for an error; a value with no line (0:0, as the objects
/// made from a cloud have) is placed at the file as a whole.
fn scene_loc(scene: &Scene, at: crate::scene::Location) -> Loc {
    if at.line == 0 {
        Loc::file(scene.file())
    } else {
        Loc::line_column(scene.file(), at.line, at.column)
    }
}

/// The help for a word of the scene the ontology does not declare: did you mean, or what the
/// ontology's `what` (`properties`, `tools`) are.
fn unknown_help(word: &str, declared: &[&str], what: &str) -> String {
    secc_model::suggest::help_or(word, declared.iter().copied(), || {
        if declared.is_empty() {
            format!("the ontology declares no {what}")
        } else {
            let list = secc_model::suggest::quoted_list(declared);
            format!("the ontology's {what} are {list}")
        }
    })
}

/// Every action's verdict for a query (prepares the ontology first; keep an [`Engine`] to run
/// many queries).
pub fn afford<'a>(
    ontology: &'a Ontology,
    scene: &'a Scene,
    query: &Query,
) -> Result<Vec<ActionVerdict<'a>>, AffordError> {
    Engine::new(ontology)?.afford(scene, query)
}

/// One action's verdict for a query.
pub fn afford_one<'a>(
    ontology: &'a Ontology,
    scene: &'a Scene,
    query: &Query,
    action: ActionId,
) -> Result<ActionVerdict<'a>, AffordError> {
    Engine::new(ontology)?.afford_one(scene, query, action)
}

/// A report for every object of the scene as main (`secc afford --all`), in file order.
pub fn afford_all_mains<'a>(
    ontology: &'a Ontology,
    scene: &'a Scene,
) -> Result<Vec<AffordReport<'a>>, AffordError> {
    let engine = Engine::new(ontology)?;
    Ok(engine.afford_all_mains(scene)?.collect())
}

#[cfg(test)]
mod tests {
    use std::fmt::Write as _;

    use super::{Engine, Query};
    use crate::scene::Scene;
    use secc_tables::ONTOLOGY;

    /// A small deterministic generator (xorshift), so the test needs no crate.
    struct Rng(u64);

    impl Rng {
        fn below(&mut self, n: usize) -> usize {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 % n as u64) as usize
        }
    }

    /// A random scene: a forest of supports, side contacts between siblings, some objects
    /// described (with 0 to 3 of the ontology's properties), the others not.
    fn random_scene(seed: u64) -> String {
        let mut rng = Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1);
        let properties = [
            "liquid",
            "container",
            "breakable",
            "cover",
            "hollow",
            "rigid",
            "pourable",
        ];
        let n = 6 + rng.below(16);
        let mut on: Vec<Option<usize>> = Vec::new();
        let mut objects = Vec::new();
        for i in 0..n {
            let support = (i > 0 && rng.below(5) != 0).then(|| rng.below(i));
            on.push(support);
            let mut o = format!(r#"{{"id": "o{i}""#);
            if let Some(s) = support {
                o += &format!(r#", "on": "o{s}""#);
            }
            if rng.below(3) == 0 {
                let k = rng.below(4);
                let mut names: Vec<&str> = (0..k).map(|_| properties[rng.below(7)]).collect();
                names.sort_unstable();
                names.dedup();
                let list: Vec<String> = names.iter().map(|p| format!("\"{p}\"")).collect();
                o += &format!(r#", "attributes": [{}]"#, list.join(", "));
            }
            objects.push(o + "}");
        }
        let mut touches = Vec::new();
        for a in 0..n {
            for b in a + 1..n {
                let unrelated = on[a] != Some(b) && on[b] != Some(a);
                if unrelated && on[a] == on[b] && on[a].is_some() && rng.below(3) == 0 {
                    touches.push(format!(r#"["o{a}", "o{b}"]"#));
                }
            }
        }
        format!(
            r#"{{"name": "random{seed}", "objects": [{}], "touches": [{}]}}"#,
            objects.join(", "),
            touches.join(", ")
        )
    }

    #[test]
    fn pruning_the_binding_search_changes_no_verdict() {
        let pruned = Engine::new(&ONTOLOGY).expect("prepares");
        let mut full = Engine::new(&ONTOLOGY).expect("prepares");
        full.prune = false;
        let mut verdicts = 0;
        let mut work = String::new();
        for seed in 0..150 {
            let json = random_scene(seed);
            let scene = Scene::from_json_str(&json, "random.json").expect("a valid scene");
            let ids: Vec<String> = scene.indices().map(|o| scene.id(o).to_string()).collect();
            let mut queries: Vec<Query> = ids.iter().map(|m| Query::main(m.clone())).collect();
            // Queries that give the primary, the secondary or both.
            for (k, m) in ids.iter().enumerate() {
                let other = &ids[(k * 7 + 3) % ids.len()];
                let third = &ids[(k * 5 + 1) % ids.len()];
                if other == m || third == m || third == other {
                    continue;
                }
                queries.push(Query::main(m.clone()).with_primary(other.clone()));
                queries.push(Query::main(m.clone()).with_secondary(other.clone()));
                queries.push(
                    Query::main(m.clone())
                        .with_primary(other.clone())
                        .with_secondary(third.clone()),
                );
            }
            let (mut pruned_tried, mut full_tried) = (0, 0);
            for q in &queries {
                let a = pruned.report(&scene, q).expect("valid query");
                let b = full.report(&scene, q).expect("valid query");
                pruned_tried += a.verdicts.iter().map(|v| v.bindings_tried()).sum::<u64>();
                full_tried += b.verdicts.iter().map(|v| v.bindings_tried()).sum::<u64>();
                let (a, b) = (
                    serde_json::to_string(&a).expect("json"),
                    serde_json::to_string(&b).expect("json"),
                );
                assert_eq!(a, b, "seed {seed}, {q:?}");
                verdicts += ONTOLOGY.actions.len();
            }
            assert!(pruned_tried <= full_tried, "seed {seed}");
            let _ = writeln!(
                work,
                "seed {seed:3}: {pruned_tried:6} pruned, {full_tried:6} full"
            );
        }
        assert!(verdicts > 100_000, "{verdicts}");
        // The work of the search, pinned: a change that makes pruning or an early stop weaker
        // (or stronger) shows here as a reviewed snapshot diff, though no verdict changes.
        insta::assert_snapshot!("binding_search_work", work);
    }

    /// User actions with three free roles tied by constraints among themselves: the search
    /// binds them last, from one shared neighbourhood. The shipped actions have at most two
    /// free roles.
    fn free_role_actions() -> secc_model::Ontology {
        let shipped = include_str!("../../../../ontology.sec");
        let mut src = shipped.to_string();
        for r in ["r1", "r2", "r3"] {
            src += &format!("\nrole {r} {{\n    main {r} : always N\n}}\n");
        }
        let rows = "        main r1 : N N N\n        main r2 : N N N\n        main r3 : N N N\n";
        for (name, require) in [
            // Rarely all hold in a sparse scene: the search explores.
            (
                "triangle",
                "touching(r1, r2), touching(r2, r3), touching(r1, r3)",
            ),
            ("chain", "touching(r1, r2), touching(r2, r3), r1 != r3"),
            // Fails on roles bound last: nothing about r1 decides it.
            ("late", "touching(r2, r3), not same_support(r2, r3)"),
            (
                "apart",
                "not touching(r1, r2), same_support(r1, r3), touching(r2, r3)",
            ),
        ] {
            src += &format!(
                "\naction {name} \"{name}\" {{\n    category with_main_support / hand_main_support\n    \
                 roles hand main r1 r2 r3\n    sec {{\n        hand main : N T N\n{rows}    }}\n    \
                 require {require}\n    primitives {{ move(main, approach) move(main, retreat) \
                 move(home) }}\n}}\n"
            );
        }
        match secc_front::compile_str(&src, "free_roles.sec") {
            Ok(c) => c.ontology,
            Err(report) => panic!("{report}"),
        }
    }

    /// A table with the main and 12 objects on it, a third of the pairs touching (seeded); for
    /// every other seed none touch, so every action above fails on its last roles.
    fn crowded_touching(seed: u64) -> String {
        let mut rng = Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1);
        let mut objects = vec![r#"{"id": "table"}"#.to_string()];
        objects.push(r#"{"id": "m", "on": "table"}"#.to_string());
        objects.extend((0..12).map(|i| format!(r#"{{"id": "o{i}", "on": "table"}}"#)));
        let mut touches = Vec::new();
        for i in 0..12 {
            for j in i + 1..12 {
                if seed % 4 == 1 && rng.below(3) == 0 {
                    touches.push(format!(r#"["o{i}", "o{j}"]"#));
                }
            }
        }
        format!(
            r#"{{"name": "crowded", "objects": [{}], "touches": [{}]}}"#,
            objects.join(", "),
            touches.join(", ")
        )
    }

    #[test]
    fn pruning_free_roles_changes_no_verdict_and_its_work_is_pinned() {
        use secc_model::ontology::ActionId;
        let ontology = free_role_actions();
        let pruned = Engine::new(&ontology).expect("prepares");
        let mut full = Engine::new(&ontology).expect("prepares");
        full.prune = false;
        let first = ontology.actions.len() - 4;
        let mut work = String::new();
        for seed in 0..40 {
            // The random corpus, and a crowded table whose objects touch at random: there the
            // free roles have a dozen candidates each.
            let json = if seed % 2 == 0 {
                random_scene(seed)
            } else {
                crowded_touching(seed)
            };
            let scene = Scene::from_json_str(&json, "random.json").expect("valid");
            let (mut pruned_tried, mut full_tried) = (0, 0);
            for m in scene.indices() {
                let q = Query::main(scene.id(m));
                for action in (first..ontology.actions.len()).map(|a| ActionId(a as u32)) {
                    let a = pruned.afford_one(&scene, &q, action).expect("valid query");
                    let b = full.afford_one(&scene, &q, action).expect("valid query");
                    pruned_tried += a.bindings_tried();
                    full_tried += b.bindings_tried();
                    assert_eq!(
                        serde_json::to_string(&a).expect("json"),
                        serde_json::to_string(&b).expect("json"),
                        "seed {seed}, main {}, {}",
                        scene.id(m),
                        a.action().name
                    );
                }
            }
            assert!(pruned_tried <= full_tried, "seed {seed}");
            let _ = writeln!(
                work,
                "seed {seed:2}: {pruned_tried:6} pruned, {full_tried:7} full"
            );
        }
        insta::assert_snapshot!("free_role_search_work", work);
    }

    /// A table of `n` objects beside the main, which carries a cup (a tower).
    fn crowded_tower(n: usize) -> Scene {
        let mut objects = vec![
            r#"{"id": "table"}"#.to_string(),
            r#"{"id": "main", "on": "table", "attributes": []}"#.to_string(),
            r#"{"id": "cup", "on": "main"}"#.to_string(),
        ];
        objects.extend((0..n).map(|i| format!(r#"{{"id": "s{i}", "on": "table"}}"#)));
        let json = format!(
            r#"{{"name": "tower", "objects": [{}]}}"#,
            objects.join(", ")
        );
        Scene::from_json_str(&json, "tower.json").expect("a valid scene")
    }

    #[test]
    fn a_given_main_that_fails_layer_2_stops_the_search_at_its_first_binding() {
        // put on top: the main may not be a tower, and its only `forbids` is on the main, so
        // every binding of primary and secondary gets the same verdict: the first decides.
        let scene = crowded_tower(200);
        let put_on_top = ONTOLOGY.action_named("put_on_top").expect("shipped").id;
        let mut full = Engine::new(&ONTOLOGY).expect("prepares");
        for prune in [true, false] {
            full.prune = prune;
            let v = full
                .afford_one(&scene, &Query::main("main"), put_on_top)
                .expect("valid");
            assert_eq!(v.kind(), super::VerdictKind::Denied, "{}", v.reason());
            assert!(v.reason().contains("layer 2"), "{}", v.reason());
            // About one candidate per role, however many objects could be the secondary.
            assert!(
                v.bindings_tried() <= 4,
                "pruning {prune}: {}",
                v.bindings_tried()
            );
        }
    }

    #[test]
    fn pruning_skips_secondaries_that_cannot_beat_the_best() {
        // Every object beside the main carries a cup: as the secondary of put on top each
        // fails layer 2 the same way, so once one has, pruning tries no other.
        let mut objects = vec![
            r#"{"id": "table"}"#.to_string(),
            r#"{"id": "main", "on": "table"}"#.to_string(),
        ];
        for i in 0..100 {
            objects.push(format!(r#"{{"id": "s{i}", "on": "table"}}"#));
            objects.push(format!(r#"{{"id": "cup{i}", "on": "s{i}"}}"#));
        }
        let json = format!(r#"{{"name": "cups", "objects": [{}]}}"#, objects.join(", "));
        let scene = Scene::from_json_str(&json, "cups.json").expect("valid");
        let put_on_top = ONTOLOGY.action_named("put_on_top").expect("shipped").id;
        let mut engine = Engine::new(&ONTOLOGY).expect("prepares");
        let mut run = |prune| {
            engine.prune = prune;
            let v = engine
                .afford_one(&scene, &Query::main("main"), put_on_top)
                .expect("valid");
            (v.reason(), v.bindings_tried())
        };
        let (pruned, full) = (run(true), run(false));
        assert_eq!(pruned.0, full.0);
        assert!(pruned.0.contains("(secondary)"), "{}", pruned.0);
        assert!(full.1 >= 100, "every object beside the main: {}", full.1);
        assert!(pruned.1 <= 5, "{} tried", pruned.1);
    }
}
