//! Test support shared by the engine tests and the bench: ontologies built with the model types
//! directly, without the language (so a test of the engine does not also test the compiler, and
//! can build shapes the language would reject), and the paper's Table 2 cell by cell.
//!
//! The 29 actions of Table 2 are authored from the paper and the facts it leaves out (the role
//! definitions, the permitted topologies of every action, the support directions layer 1
//! needs), the same facts `ontology.sec` states; `tests/table2.rs` checks both against the table.
#![allow(dead_code)]

use std::borrow::Cow;

use secc::ontology::{
    Action, ActionId, Cell, Constraint, NameEntry, Ontology, Primitive, Property, PropertyId,
    Relation, Role, RoleId, RoleRef, Sec, SecRow, Topology, TopologyRule, Transform,
};

pub const HAND: RoleId = RoleId(0);
pub const MAIN: RoleId = RoleId(1);
pub const PRIMARY: RoleId = RoleId(2);
pub const SECONDARY: RoleId = RoleId(3);
pub const LOAD: RoleId = RoleId(4);
pub const CONTAINER: RoleId = RoleId(5);
pub const SUPPORT: RoleId = RoleId(6);
pub const TOOL: RoleId = RoleId(7);

pub const PROPERTIES: [&str; 6] = [
    "liquid",
    "container",
    "breakable",
    "covered",
    "hollow",
    "attached",
];

pub fn r(role: RoleId) -> RoleRef {
    RoleRef::Role(role)
}

pub fn sup(role: RoleId) -> RoleRef {
    RoleRef::Support(role)
}

pub fn property(name: &str) -> PropertyId {
    PropertyId(
        PROPERTIES
            .iter()
            .position(|&p| p == name)
            .expect("a test property") as u32,
    )
}

fn roles() -> Vec<Role> {
    let role = |id: RoleId, name: &'static str, robot: bool, derived: bool| Role {
        id,
        name: Cow::Borrowed(name),
        doc: Cow::Borrowed(""),
        robot,
        moved: false,
        derived,
        rules: Cow::Owned(Vec::new()),
        line: 1,
    };
    vec![
        role(HAND, "hand", true, false),
        role(MAIN, "main", false, false),
        role(PRIMARY, "primary", false, false),
        role(SECONDARY, "secondary", false, false),
        role(LOAD, "load", false, false),
        role(CONTAINER, "container", false, false),
        role(SUPPORT, "support", false, true),
        role(TOOL, "tool", true, false),
    ]
}

/// An action under construction.
pub struct ActionSpec {
    pub ident: &'static str,
    pub name: &'static str,
    pub roles: Vec<RoleId>,
    pub rows: Vec<(RoleRef, RoleRef, &'static str)>,
    pub require: Vec<(Relation, RoleRef, RoleRef, bool)>,
    pub topologies: Vec<(RoleRef, &'static str)>,
    pub needs: Vec<(&'static str, RoleRef)>,
    pub primitives: Vec<Primitive>,
}

/// A new action with a hand and a main, rows `hand–main N T N` and `main–support(main) T T T`.
pub fn spec(name: &'static str) -> ActionSpec {
    ActionSpec {
        ident: name,
        name,
        roles: vec![HAND, MAIN],
        rows: vec![(r(HAND), r(MAIN), "N T N"), (r(MAIN), sup(MAIN), "T T T")],
        require: Vec::new(),
        topologies: Vec::new(),
        needs: Vec::new(),
        primitives: vec![
            Primitive::Move {
                object: r(MAIN),
                transform: Transform::Approach,
            },
            Primitive::Move {
                object: r(MAIN),
                transform: Transform::Strike,
            },
            Primitive::Home,
        ],
    }
}

impl ActionSpec {
    pub fn ident(mut self, ident: &'static str) -> Self {
        self.ident = ident;
        self
    }
    pub fn roles(mut self, roles: &[RoleId]) -> Self {
        self.roles = roles.to_vec();
        self
    }
    /// Replaces the rows.
    pub fn rows(mut self, rows: &[(RoleRef, RoleRef, &'static str)]) -> Self {
        self.rows = rows.to_vec();
        self
    }
    pub fn require(mut self, relation: Relation, a: RoleRef, b: RoleRef, holds: bool) -> Self {
        self.require.push((relation, a, b, holds));
        self
    }
    /// `cases`: letters S (single), N (neighbour), T (tower).
    pub fn topology(mut self, role: RoleRef, cases: &'static str) -> Self {
        self.topologies.push((role, cases));
        self
    }
    pub fn need(mut self, property: &'static str, role: RoleRef) -> Self {
        self.needs.push((property, role));
        self
    }
    pub fn primitives(mut self, primitives: &[Primitive]) -> Self {
        self.primitives = primitives.to_vec();
        self
    }
}

fn cells(text: &str) -> Vec<Cell> {
    text.split_whitespace()
        .map(|c| Cell::from_symbol(c).expect("a cell"))
        .collect()
}

fn cases(letters: &str) -> Vec<Topology> {
    letters
        .chars()
        .map(|c| match c {
            'S' => Topology::Single,
            'N' => Topology::Neighbour,
            'T' => Topology::Tower,
            other => panic!("no topology letter {other}"),
        })
        .collect()
}

/// Compiles specs into an ontology, as the DSL compiler would.
pub fn ontology(specs: Vec<ActionSpec>) -> Ontology {
    let mut line = 10;
    let mut next_line = || {
        line += 1;
        line
    };
    let actions: Vec<Action> = specs
        .into_iter()
        .enumerate()
        .map(|(i, s)| {
            let keyframes = s.rows.first().map_or(0, |row| cells(row.2).len() as u32);
            Action {
                id: ActionId(i as u32),
                ident: Cow::Owned(s.ident.to_string()),
                name: Cow::Owned(s.name.to_string()),
                doc: Cow::Borrowed(""),
                category: Cow::Borrowed("test"),
                subcategory: Cow::Borrowed("test"),
                roles: Cow::Owned(s.roles),
                sec: Sec {
                    rows: Cow::Owned(
                        s.rows
                            .iter()
                            .map(|&(a, b, c)| SecRow {
                                a,
                                b,
                                cells: Cow::Owned(cells(c)),
                                line: next_line(),
                            })
                            .collect(),
                    ),
                    keyframes,
                },
                require: Cow::Owned(
                    s.require
                        .iter()
                        .map(|&(relation, a, b, holds)| Constraint {
                            relation,
                            a,
                            b,
                            holds,
                            line: next_line(),
                        })
                        .collect(),
                ),
                topologies: Cow::Owned(
                    s.topologies
                        .iter()
                        .map(|&(role, letters)| TopologyRule {
                            role,
                            permitted: Cow::Owned(cases(letters)),
                            line: next_line(),
                        })
                        .collect(),
                ),
                needs: Cow::Owned(
                    s.needs
                        .iter()
                        .map(|&(p, role)| secc::ontology::Need {
                            property: property(p),
                            role,
                            line: next_line(),
                        })
                        .collect(),
                ),
                forbids: Cow::Owned(Vec::new()),
                tool: None,
                primitives: Cow::Owned(s.primitives),
                line: next_line(),
            }
        })
        .collect();
    let mut by_name: Vec<NameEntry> = actions
        .iter()
        .flat_map(|a| {
            let mut names = vec![a.ident.clone()];
            if a.name != a.ident {
                names.push(a.name.clone());
            }
            names
                .into_iter()
                .map(move |name| NameEntry { name, action: a.id })
        })
        .collect();
    by_name.sort();
    Ontology {
        source: Cow::Borrowed("tests/support/mod.rs"),
        doc: Cow::Borrowed(""),
        roles: Cow::Owned(roles()),
        properties: Cow::Owned(
            PROPERTIES
                .iter()
                .enumerate()
                .map(|(i, &name)| Property {
                    id: PropertyId(i as u32),
                    name: Cow::Borrowed(name),
                    doc: Cow::Borrowed(""),
                    line: 2,
                })
                .collect(),
        ),
        tools: Cow::Owned(Vec::new()),
        categories: Cow::Owned(Vec::new()),
        actions: Cow::Owned(actions),
        by_name: Cow::Owned(by_name),
    }
}

use Relation::{Same, SameSupport, Touching};

/// Main lies on the primary: `primary == support(main)`, main touches it.
fn on_primary(s: ActionSpec, row: &'static str) -> ActionSpec {
    s.roles(&[HAND, MAIN, PRIMARY])
        .rows(&[(r(HAND), r(MAIN), "N T T N"), (r(MAIN), r(PRIMARY), row)])
        .require(Same, r(PRIMARY), sup(MAIN), true)
}

fn pick_place(s: ActionSpec) -> ActionSpec {
    s.roles(&[HAND, MAIN, PRIMARY, SECONDARY])
        .rows(&[
            (r(HAND), r(MAIN), "N T T T N"),
            (r(MAIN), r(PRIMARY), "T T N N N"),
            (r(MAIN), r(SECONDARY), "N N N T T"),
        ])
        .primitives(&[
            Primitive::Move {
                object: r(MAIN),
                transform: Transform::Approach,
            },
            Primitive::Grasp(r(MAIN)),
            Primitive::Move {
                object: r(MAIN),
                transform: Transform::Lift,
            },
            Primitive::Move {
                object: r(SECONDARY),
                transform: Transform::PlaceOnTop,
            },
            Primitive::Release(r(MAIN)),
            Primitive::Home,
        ])
}

fn push_to(s: ActionSpec) -> ActionSpec {
    s.roles(&[HAND, MAIN, SECONDARY])
        .rows(&[
            (r(HAND), r(MAIN), "N T T N"),
            (r(MAIN), r(SECONDARY), "N N T T"),
            (r(MAIN), sup(MAIN), "T T T N"),
        ])
        .require(SameSupport, r(MAIN), r(SECONDARY), true)
        .require(Touching, r(MAIN), r(SECONDARY), false)
}

/// One column of Table 2: the scene and the query.
pub struct Column {
    pub name: String,
    pub scene: String,
    pub main: String,
    pub primary: String,
    pub secondary: String,
}

/// Table 2: its columns, and per action row (name, one symbol Y / - / n per column).
pub fn table2() -> (Vec<Column>, Vec<(String, Vec<char>)>) {
    let text = include_str!("../data/table2.tsv");
    let mut columns = Vec::new();
    let mut rows = Vec::new();
    let mut section = "";
    for line in text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
    {
        let fields: Vec<&str> = line.split('\t').collect();
        match fields[0] {
            "column" | "row" => section = fields[0],
            _ if section == "column" => columns.push(Column {
                name: fields[0].to_string(),
                scene: fields[1].to_string(),
                main: fields[2].to_string(),
                primary: fields[3].to_string(),
                secondary: fields[4].to_string(),
            }),
            _ => rows.push((
                fields[1].to_string(),
                fields[2..]
                    .iter()
                    .map(|c| c.chars().next().expect("a cell"))
                    .collect(),
            )),
        }
    }
    (columns, rows)
}

/// A scene of `examples/scenes/`.
pub fn example_scene(name: &str) -> secc::scene::Scene {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(format!("examples/scenes/{name}.json"));
    secc::scene::Scene::from_path(&path).expect("the example scenes are valid")
}

/// Every support and every contact of a scene, by id: `(a, b, "on" | "touches")`, sorted, for
/// comparing touch graphs built different ways.
pub fn relations(scene: &secc::scene::Scene) -> Vec<(String, String, &'static str)> {
    let mut out = Vec::new();
    for a in scene.indices() {
        for b in scene.indices() {
            if scene.support_of(a) == Some(b) {
                out.push((scene.id(a).to_string(), scene.id(b).to_string(), "on"));
            } else if a < b && scene.touching(a, b) && scene.support_of(b) != Some(a) {
                out.push((scene.id(a).to_string(), scene.id(b).to_string(), "touches"));
            }
        }
    }
    out.sort();
    out
}

/// A user action `many` with `k` free roles, none of which may touch the main, failing only on
/// its last constraint (`touching(r{k-1}, r{k})`): with 60 candidates a role, 60^k bindings.
pub fn many_roles(k: usize) -> Ontology {
    let shipped = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/ontology.sec"))
        .expect("the shipped ontology");
    let roles: Vec<String> = (1..=k).map(|i| format!("r{i}")).collect();
    let mut src = shipped;
    for r in &roles {
        src += &format!("\nrole {r} {{\n    main {r} : always N\n}}\n");
    }
    let rows: String = roles
        .iter()
        .map(|r| format!("        main {r} : N N N\n"))
        .collect();
    src += &format!(
        "\naction many \"many\" {{\n    category with_main_support / hand_main_support\n    \
         roles hand main {}\n    sec {{\n        hand main : N T N\n{rows}    }}\n    \
         require touching(r{}, r{k})\n    primitives {{ move(main, approach) move(main, retreat) \
         move(home) }}\n}}\n",
        roles.join(" "),
        k - 1
    );
    secc::compile_str(&src, "many.sec")
        .expect("a valid ontology")
        .ontology
}
