//! The compiled ontology: plain, typed tables.
//!
//! Every list and string is a [`Cow`], so the same types hold the static tables generated from
//! `ontology.sec` (`Cow::Borrowed`, built at compile time, see `secc-tables`) and an
//! ontology compiled from a user's file at run time (`Cow::Owned`). Nothing here knows about the
//! parser or its diagnostics.

use std::borrow::Cow;
use std::fmt;

/// Text in the model: a `&'static str` in the generated tables, owned when compiled at run time.
pub type Text = Cow<'static, str>;
/// A list in the model: a `&'static [T]` in the generated tables, owned when compiled at run time.
pub type List<T> = Cow<'static, [T]>;

/// Index of a role in [`Ontology::roles`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct RoleId(pub u32);

/// Index of an action in [`Ontology::actions`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct ActionId(pub u32);

/// Index of an object property (knowledge term) in [`Ontology::properties`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct PropertyId(pub u32);

/// Index of a kind of tool in [`Ontology::tools`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct ToolId(pub u32);

/// Index of a keyframe (a SEC column); keyframe 0 is the precondition.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Keyframe(pub u32);

/// A SEC cell: the relation of two objects at one keyframe.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Cell {
    /// The two objects touch.
    T,
    /// The two objects do not touch.
    N,
    /// One of the two objects is absent (not created yet, destroyed, or hidden).
    A,
}

impl Cell {
    /// All three, in the order the docs list them.
    pub const ALL: [Cell; 3] = [Cell::T, Cell::N, Cell::A];

    /// What the cell says, in words (editors show it on hover).
    pub fn meaning(self) -> &'static str {
        match self {
            Cell::T => "the two objects touch",
            Cell::N => "the two objects do not touch",
            Cell::A => "one of the two objects is absent (not created yet, destroyed, or hidden)",
        }
    }

    /// The cell as its one-letter symbol.
    pub fn symbol(self) -> char {
        match self {
            Cell::T => 'T',
            Cell::N => 'N',
            Cell::A => 'A',
        }
    }

    /// Parses `T`, `N` or `A`.
    pub fn from_symbol(symbol: &str) -> Option<Cell> {
        match symbol {
            "T" => Some(Cell::T),
            "N" => Some(Cell::N),
            "A" => Some(Cell::A),
            _ => None,
        }
    }
}

impl fmt::Display for Cell {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.symbol())
    }
}

/// A role as it appears in an action: the role itself, or the object it rests on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum RoleRef {
    /// The object bound to the role.
    Role(RoleId),
    /// The support of the object bound to the role (`support(main)`): what it rests on.
    Support(RoleId),
}

impl RoleRef {
    /// The role this reference starts from (`main` for both `main` and `support(main)`).
    pub fn base(self) -> RoleId {
        match self {
            RoleRef::Role(role) | RoleRef::Support(role) => role,
        }
    }
}

/// One end of the role pair a [`RowRule`] applies to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Term {
    /// Exactly this role reference.
    Ref(RoleRef),
    /// `*`: any role.
    Any,
    /// The parameter of a derived role (`of` in `role support(of)`): any role.
    Param,
    /// The derived role applied to the parameter (`support(of)`).
    DerivedOfParam,
}

/// A condition on one SEC row, over the cells T N A.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Pattern {
    /// `starts C`: the first cell is C.
    Starts(Cell),
    /// `ends C`: the last cell is C.
    Ends(Cell),
    /// `always C`: every cell is C.
    Always(Cell),
    /// `never C`: no cell is C.
    Never(Cell),
    /// `once C`: at least one cell is C.
    Once(Cell),
    /// `becomes C`: the first cell is not C and the last one is.
    Becomes(Cell),
    /// `changes`: the last cell differs from the first.
    Changes,
}

impl Pattern {
    /// The DSL keywords of the patterns: the six that take a cell (`starts T`), then `changes`.
    pub const KEYWORDS: [&'static str; 7] = [
        "starts", "ends", "always", "never", "once", "becomes", "changes",
    ];

    /// What the pattern written with `keyword` asks of a row (docs/language.md, "Roles"), for
    /// editors.
    pub fn meaning(keyword: &str) -> Option<&'static str> {
        Some(match keyword {
            "starts" => "`starts C`: the row begins with C",
            "ends" => "`ends C`: the row ends with C",
            "always" => "`always C`: the row has C in every cell",
            "never" => "`never C`: the row has no C",
            "once" => "`once C`: the row has C at least once",
            "becomes" => "`becomes C`: the row does not begin with C and ends with C",
            "changes" => "`changes`: the row ends with another cell than it begins with",
            _ => return None,
        })
    }

    /// Whether a row of cells satisfies the pattern. An empty row satisfies nothing but `never`.
    pub fn matches(self, cells: &[Cell]) -> bool {
        let (first, last) = match (cells.first(), cells.last()) {
            (Some(&first), Some(&last)) => (first, last),
            _ => return matches!(self, Pattern::Never(_)),
        };
        match self {
            Pattern::Starts(c) => first == c,
            Pattern::Ends(c) => last == c,
            Pattern::Always(c) => cells.iter().all(|&x| x == c),
            Pattern::Never(c) => cells.iter().all(|&x| x != c),
            Pattern::Once(c) => cells.contains(&c),
            Pattern::Becomes(c) => first != c && last == c,
            Pattern::Changes => first != last,
        }
    }
}

impl fmt::Display for Pattern {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Pattern::Starts(c) => write!(f, "starts {c}"),
            Pattern::Ends(c) => write!(f, "ends {c}"),
            Pattern::Always(c) => write!(f, "always {c}"),
            Pattern::Never(c) => write!(f, "never {c}"),
            Pattern::Once(c) => write!(f, "once {c}"),
            Pattern::Becomes(c) => write!(f, "becomes {c}"),
            Pattern::Changes => write!(f, "changes"),
        }
    }
}

/// Part of a role's definition: how every SEC row between the two terms must behave.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RowRule {
    /// One end of the pair (the order of the two ends does not matter: touching is symmetric).
    pub a: Term,
    /// The other end of the pair.
    pub b: Term,
    /// All of these must hold.
    pub patterns: List<Pattern>,
    /// Line of the rule in the source.
    pub line: u32,
}

/// A role objects can play in an action, defined by how its SEC rows behave.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Role {
    /// Its index.
    pub id: RoleId,
    /// Its name (`main`); for a derived role the name of the function (`support`).
    pub name: Text,
    /// Its `///` documentation.
    pub doc: Text,
    /// Brought by the robot (the hand, a tool it holds): never bound to an object of the scene.
    pub robot: bool,
    /// Its object is moved by the action (`role load moved`), so a root (an object that rests on
    /// nothing and stands on the world, like a table) is never bound to it. Never set together
    /// with `robot` or `derived`.
    pub moved: bool,
    /// A derived role (`support(of)`): used as `support(main)`, found in the scene, never bound.
    pub derived: bool,
    /// The row rules that define it.
    pub rules: List<RowRule>,
    /// Line of the declaration in the source.
    pub line: u32,
}

/// A known object property (`liquid`, `container`, ...): knowledge the SEC domain cannot see.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Property {
    /// Its index.
    pub id: PropertyId,
    /// Its name, as scene files spell it in `attributes`.
    pub name: Text,
    /// Its `///` documentation.
    pub doc: Text,
    /// Line of the declaration in the source.
    pub line: u32,
}

/// A kind of tool an action can need (`tool knife`, used as `uses knife`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ToolKind {
    /// Its index.
    pub id: ToolId,
    /// Its name (`knife`).
    pub name: Text,
    /// Its `///` documentation.
    pub doc: Text,
    /// Line of the declaration in the source.
    pub line: u32,
}

/// A category of Table 1 and its sub-categories.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Category {
    /// Its identifier (`with_main_support`).
    pub name: Text,
    /// Its `///` documentation.
    pub doc: Text,
    /// Its sub-categories: identifier and documentation.
    pub subcategories: List<(Text, Text)>,
    /// Line of the declaration in the source.
    pub line: u32,
}

/// One row of a SEC: how the relation of two roles changes over the keyframes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SecRow {
    /// One object of the pair.
    pub a: RoleRef,
    /// The other object of the pair.
    pub b: RoleRef,
    /// One cell per keyframe; the first is the precondition.
    pub cells: List<Cell>,
    /// Line of the row in the source.
    pub line: u32,
}

impl SecRow {
    /// The cell at a keyframe.
    pub fn at(&self, keyframe: Keyframe) -> Option<Cell> {
        self.cells.get(keyframe.0 as usize).copied()
    }
}

/// A relation a constraint asserts between two roles.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Relation {
    /// `touching(a, b)`.
    Touching,
    /// `same_support(a, b)`: both rest on the same object.
    SameSupport,
    /// `a == b`: the same object.
    Same,
}

/// A precondition between two roles that the first SEC column cannot say (who rests on whom).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Constraint {
    /// The relation.
    pub relation: Relation,
    /// Its first argument.
    pub a: RoleRef,
    /// Its second argument.
    pub b: RoleRef,
    /// `false` for the negated forms (`not touching`, `!=`).
    pub holds: bool,
    /// Line of the constraint in the source.
    pub line: u32,
}

/// The three cases of Fig. 4 a touch subgraph around an object reduces to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Topology {
    /// The object touches only its support.
    Single,
    /// It touches a neighbour that touches the same support.
    Neighbour,
    /// It touches an object that does not touch its support (a tower).
    Tower,
}

impl Topology {
    /// All three, in order.
    pub const ALL: [Topology; 3] = [Topology::Single, Topology::Neighbour, Topology::Tower];

    /// The DSL keyword.
    pub fn keyword(self) -> &'static str {
        match self {
            Topology::Single => "single",
            Topology::Neighbour => "neighbour",
            Topology::Tower => "tower",
        }
    }

    /// What the case means (docs/language.md, `topology`), for editors.
    pub fn meaning(self) -> &'static str {
        match self {
            Topology::Single => "the object touches only its support",
            Topology::Neighbour => "it touches an object that touches the same support",
            Topology::Tower => {
                "it touches an object that does not touch its support, e.g. something resting on it"
            }
        }
    }

    /// Parses the DSL keyword.
    pub fn from_keyword(word: &str) -> Option<Topology> {
        Topology::ALL.into_iter().find(|t| t.keyword() == word)
    }
}

impl fmt::Display for Topology {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.keyword())
    }
}

/// The topologies an action permits for one role; every subgraph around it must be one of them.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TopologyRule {
    /// The role whose subgraphs are checked.
    pub role: RoleRef,
    /// The permitted cases.
    pub permitted: List<Topology>,
    /// Line of the rule in the source.
    pub line: u32,
}

impl TopologyRule {
    /// Whether a case is permitted.
    pub fn permits(&self, topology: Topology) -> bool {
        self.permitted.contains(&topology)
    }
}

/// Object knowledge about one object: the object bound to `role` has `property`. An action's
/// `needs` ask for it; its `forbids` (vetoes) are the same shape and deny the action when the
/// scene states it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Need {
    /// The property.
    pub property: PropertyId,
    /// The object that must have it.
    pub role: RoleRef,
    /// Line of the need in the source.
    pub line: u32,
}

/// How `move(object, T)` places the end effector relative to the object: the transform T.
///
/// The vocabulary is fixed here because the planner must give each one numbers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Transform {
    /// Pre-contact pose near the object, along the best free direction.
    Approach,
    /// Straight up from the current pose, clear of the support.
    Lift,
    /// Lower the held object onto the object's top surface.
    PlaceOnTop,
    /// Lower the held (hollow) object over the object, covering it.
    PlaceOver,
    /// Lower the held object down beside the object, onto its support.
    PlaceBeside,
    /// Push along a free horizontal direction.
    Push,
    /// Push towards the object until contact.
    PushTo,
    /// Push away from the object.
    PushAway,
    /// A short, fast hit along the approach direction.
    Strike,
    /// Press down into the object.
    Press,
    /// A tangential stroke over the object's surface (draw, rub, scratch).
    Stroke,
    /// Move the tool down through the object to its support.
    Cut,
    /// Drive the tool into the object along the approach direction.
    Pierce,
    /// Scoop along the object's surface.
    Scoop,
    /// Circle the tool inside the object.
    Stir,
    /// Wedge the tool under the object and rotate it up.
    Lever,
    /// Tilt the held object over the object (pouring).
    Tilt,
    /// Tilt back upright.
    Untilt,
    /// Back off along the approach direction.
    Retreat,
    /// The robot's home pose (`move(home)`).
    Home,
}

impl Transform {
    /// Every transform, in declaration order.
    pub const ALL: [Transform; 20] = [
        Transform::Approach,
        Transform::Lift,
        Transform::PlaceOnTop,
        Transform::PlaceOver,
        Transform::PlaceBeside,
        Transform::Push,
        Transform::PushTo,
        Transform::PushAway,
        Transform::Strike,
        Transform::Press,
        Transform::Stroke,
        Transform::Cut,
        Transform::Pierce,
        Transform::Scoop,
        Transform::Stir,
        Transform::Lever,
        Transform::Tilt,
        Transform::Untilt,
        Transform::Retreat,
        Transform::Home,
    ];

    /// The DSL name.
    pub fn keyword(self) -> &'static str {
        match self {
            Transform::Approach => "approach",
            Transform::Lift => "lift",
            Transform::PlaceOnTop => "place_on_top",
            Transform::PlaceOver => "place_over",
            Transform::PlaceBeside => "place_beside",
            Transform::Push => "push",
            Transform::PushTo => "push_to",
            Transform::PushAway => "push_away",
            Transform::Strike => "strike",
            Transform::Press => "press",
            Transform::Stroke => "stroke",
            Transform::Cut => "cut",
            Transform::Pierce => "pierce",
            Transform::Scoop => "scoop",
            Transform::Stir => "stir",
            Transform::Lever => "lever",
            Transform::Tilt => "tilt",
            Transform::Untilt => "untilt",
            Transform::Retreat => "retreat",
            Transform::Home => "home",
        }
    }

    /// What the transform does (the variants' documentation), for editors.
    pub fn meaning(self) -> &'static str {
        match self {
            Transform::Approach => {
                "pre-contact pose near the object, along the best free direction"
            }
            Transform::Lift => "straight up from the current pose, clear of the support",
            Transform::PlaceOnTop => "lower the held object onto the object's top surface",
            Transform::PlaceOver => "lower the held (hollow) object over the object, covering it",
            Transform::PlaceBeside => {
                "lower the held object down beside the object, onto its support"
            }
            Transform::Push => "push along a free horizontal direction",
            Transform::PushTo => "push towards the object until contact",
            Transform::PushAway => "push away from the object",
            Transform::Strike => "a short, fast hit along the approach direction",
            Transform::Press => "press down into the object",
            Transform::Stroke => {
                "a tangential stroke over the object's surface (draw, rub, scratch)"
            }
            Transform::Cut => "move the tool down through the object to its support",
            Transform::Pierce => "drive the tool into the object along the approach direction",
            Transform::Scoop => "scoop along the object's surface",
            Transform::Stir => "circle the tool inside the object",
            Transform::Lever => "wedge the tool under the object and rotate it up",
            Transform::Tilt => "tilt the held object over the object (pouring)",
            Transform::Untilt => "tilt back upright",
            Transform::Retreat => "back off along the approach direction",
            Transform::Home => "the robot's home pose (`move(home)`)",
        }
    }

    /// Parses the DSL name.
    pub fn from_keyword(word: &str) -> Option<Transform> {
        Transform::ALL.into_iter().find(|t| t.keyword() == word)
    }
}

impl fmt::Display for Transform {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.keyword())
    }
}

/// A movement primitive of layer 3.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Primitive {
    /// `move(object, T)`: move the end effector to T applied to the object's pose.
    Move {
        /// The object the transform is relative to.
        object: RoleRef,
        /// The transform.
        transform: Transform,
    },
    /// `move(home)`: back to the robot's home pose.
    Home,
    /// `grasp(object)`: close the gripper on the object.
    Grasp(RoleRef),
    /// `release(object)`: open the gripper.
    Release(RoleRef),
}

impl Primitive {
    /// The DSL names of the primitives (`move(home)` is a `move`).
    pub const KEYWORDS: [&'static str; 3] = ["move", "grasp", "release"];

    /// What a primitive named `keyword` does (docs/language.md, `primitives`), for editors.
    pub fn meaning(keyword: &str) -> Option<&'static str> {
        match keyword {
            "move" => Some(
                "`move(role, transform)`: move the end effector to `transform` applied to the \
                 object's pose; `move(home)`: back to the robot's home pose",
            ),
            "grasp" => Some("`grasp(role)`: close the gripper on the object"),
            "release" => Some("`release(role)`: open the gripper"),
            _ => None,
        }
    }
}

/// The SEC of an action: rows of role pairs over keyframes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Sec {
    /// Its rows, in source order.
    pub rows: List<SecRow>,
    /// How many keyframes (columns) every row has.
    pub keyframes: u32,
}

/// A manipulation action with its three layers.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Action {
    /// Its index.
    pub id: ActionId,
    /// Its identifier (`take_down`).
    pub ident: Text,
    /// Its display name (`take down`).
    pub name: Text,
    /// Its `///` documentation.
    pub doc: Text,
    /// Its category of Table 1.
    pub category: Text,
    /// Its sub-category of Table 1.
    pub subcategory: Text,
    /// The roles it binds, in declaration order.
    pub roles: List<RoleId>,
    /// Layer 1: its SEC; the first column is the precondition.
    pub sec: Sec,
    /// Preconditions the SEC cannot express.
    pub require: List<Constraint>,
    /// Layer 2: permitted topologies per role.
    pub topologies: List<TopologyRule>,
    /// Object knowledge it needs.
    pub needs: List<Need>,
    /// Vetoes: object knowledge that makes it impossible when the scene states it (the object's
    /// `attributes` list the property). An object without an `attributes` list, or one that does
    /// not list the property, is not vetoed.
    pub forbids: List<Need>,
    /// The kind of tool it needs (`uses knife`), if any.
    pub tool: Option<ToolId>,
    /// Layer 3: its movement primitives, in order.
    pub primitives: List<Primitive>,
    /// Line of the declaration in the source.
    pub line: u32,
}

impl Action {
    /// Whether the action binds a role.
    pub fn binds(&self, role: RoleId) -> bool {
        self.roles.contains(&role)
    }
}

/// One entry of the by-name index: an identifier or a display name and the action it names.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct NameEntry {
    /// The identifier or display name.
    pub name: Text,
    /// The action.
    pub action: ActionId,
}

/// A compiled ontology.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Ontology {
    /// The file it was compiled from, as given to the compiler.
    pub source: Text,
    /// Its `//!` documentation.
    pub doc: Text,
    /// Roles, in declaration order.
    pub roles: List<Role>,
    /// Object properties, in declaration order.
    pub properties: List<Property>,
    /// Kinds of tools, in declaration order.
    pub tools: List<ToolKind>,
    /// Categories, in declaration order.
    pub categories: List<Category>,
    /// Actions, in declaration order.
    pub actions: List<Action>,
    /// Identifiers and display names, sorted by name, for binary search.
    pub by_name: List<NameEntry>,
}

impl Ontology {
    /// A role by id.
    pub fn role(&self, id: RoleId) -> &Role {
        &self.roles[id.0 as usize]
    }

    /// A role by name.
    pub fn role_named(&self, name: &str) -> Option<&Role> {
        self.roles.iter().find(|r| r.name == name)
    }

    /// A property by id.
    pub fn property(&self, id: PropertyId) -> &Property {
        &self.properties[id.0 as usize]
    }

    /// A kind of tool by id.
    pub fn tool(&self, id: ToolId) -> &ToolKind {
        &self.tools[id.0 as usize]
    }

    /// A kind of tool by name.
    pub fn tool_named(&self, name: &str) -> Option<&ToolKind> {
        self.tools.iter().find(|t| t.name == name)
    }

    /// An action by id.
    pub fn action(&self, id: ActionId) -> &Action {
        &self.actions[id.0 as usize]
    }

    /// An action by identifier or display name (binary search in [`Ontology::by_name`]).
    pub fn action_named(&self, name: &str) -> Option<&Action> {
        self.by_name
            .binary_search_by(|entry| entry.name.as_ref().cmp(name))
            .ok()
            .map(|i| self.action(self.by_name[i].action))
    }

    /// How a role reference reads in the DSL: `main`, `support(main)` ([`super::text::ref_text`]).
    pub fn ref_name(&self, role: RoleRef) -> String {
        super::text::ref_text(&self.roles, role)
    }
}

/// A row rule that applies to a SEC row, with the role it defines.
#[derive(Clone, Copy, Debug)]
pub struct AppliedRule<'a> {
    /// The role whose definition the rule is part of.
    pub role: &'a Role,
    /// The rule.
    pub rule: &'a RowRule,
}

impl Ontology {
    /// The rules a SEC row between `a` and `b` must satisfy: the rules naming the pair exactly
    /// (a derived role's parameter counts as exact), or, when there are none, the wildcard (`*`)
    /// rules that match it. The order of the pair does not matter.
    pub fn rules_for(&self, a: RoleRef, b: RoleRef) -> Vec<AppliedRule<'_>> {
        rules_for(&self.roles, a, b)
    }
}

/// [`Ontology::rules_for`] over a role table (the checker uses it before the ontology exists).
pub fn rules_for(roles: &[Role], a: RoleRef, b: RoleRef) -> Vec<AppliedRule<'_>> {
    let mut exact = Vec::new();
    let mut wildcard = Vec::new();
    for role in roles {
        for rule in role.rules.iter() {
            if !(pair_matches(rule, a, b) || pair_matches(rule, b, a)) {
                continue;
            }
            let applied = AppliedRule { role, rule };
            if rule.a == Term::Any || rule.b == Term::Any {
                wildcard.push(applied);
            } else {
                exact.push(applied);
            }
        }
    }
    if exact.is_empty() { wildcard } else { exact }
}

fn pair_matches(rule: &RowRule, a: RoleRef, b: RoleRef) -> bool {
    let mut param = None;
    term_matches(rule.a, a, &mut param) && term_matches(rule.b, b, &mut param)
}

fn term_matches(term: Term, r: RoleRef, param: &mut Option<RoleId>) -> bool {
    let mut bind = |id: RoleId| match *param {
        Some(p) => p == id,
        None => {
            *param = Some(id);
            true
        }
    };
    match (term, r) {
        (Term::Any, _) => true,
        (Term::Ref(t), r) => t == r,
        (Term::Param, RoleRef::Role(id)) => bind(id),
        (Term::DerivedOfParam, RoleRef::Support(id)) => bind(id),
        _ => false,
    }
}
