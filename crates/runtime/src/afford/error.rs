//! Why an affordance query could not be answered (a verdict, even "denied", is an answer).

use secc_model::loc::Loc;

/// An ontology the engine cannot use, or a query that does not fit the scene.
///
/// A plain enum, not a [`secc_model::loc::Located`]: most causes are in no input file (an
/// ontology's action, a query's object), so the caller gives the place. The two that are in
/// the scene file carry it ([`AffordError::at`]), boxed: the engine's hot paths return this.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
#[non_exhaustive]
pub enum AffordError {
    /// The ontology lacks a role the engine binds queries to.
    #[error("the ontology declares no role `{role}`")]
    #[diagnostic(
        code(afford_missing_role),
        url("docs/errors.md#afford_missing_role"),
        help("declare `role {role}` in the ontology")
    )]
    MissingRole {
        /// The role name.
        role: String,
    },

    /// An action does not bind the main object.
    #[error("action `{action}` (line {line}) binds no `main`")]
    #[diagnostic(
        code(afford_action_without_main),
        url("docs/errors.md#afford_action_without_main"),
        help("every action is performed on a main object: add `main` to its roles")
    )]
    ActionWithoutMain {
        /// The action.
        action: String,
        /// Its line in the ontology source.
        line: u32,
    },

    /// An action binds more scene objects than the engine supports.
    #[error(
        "action `{action}` (line {line}) binds {count} scene objects, at most {max} are supported"
    )]
    #[diagnostic(
        code(afford_too_many_roles),
        url("docs/errors.md#afford_too_many_roles"),
        help("split the action, or mark roles the robot brings as robot roles")
    )]
    TooManyRoles {
        /// The action.
        action: String,
        /// Its line in the ontology source.
        line: u32,
        /// How many roles it binds to scene objects.
        count: usize,
        /// The limit.
        max: usize,
    },

    /// An action's rule names a role the action does not bind.
    #[error("action `{action}` uses role `{role}` at line {line}, but does not bind it")]
    #[diagnostic(
        code(afford_role_not_bound),
        url("docs/errors.md#afford_role_not_bound"),
        help("add `{role}` to the action's roles")
    )]
    RoleNotBound {
        /// The action.
        action: String,
        /// The role.
        role: String,
        /// Line of the rule in the ontology source.
        line: u32,
    },

    /// The query names an object the scene does not have.
    #[error("scene `{scene}` has no object `{id}` (given as {role})")]
    #[diagnostic(
        code(afford_unknown_object),
        url("docs/errors.md#afford_unknown_object"),
        help("{help}")
    )]
    UnknownObject {
        /// The scene.
        scene: String,
        /// The query role it was given for (`main`, `primary`, `secondary`).
        role: &'static str,
        /// The id as given.
        id: String,
        /// A did-you-mean, or where to look.
        help: String,
    },

    /// The query gives one object for two roles.
    #[error("`{id}` is given as both {first} and {second}")]
    #[diagnostic(
        code(afford_same_object),
        url("docs/errors.md#afford_same_object"),
        help("the main, primary and secondary objects are different objects")
    )]
    SameObject {
        /// The object.
        id: String,
        /// One role.
        first: &'static str,
        /// The other.
        second: &'static str,
    },

    /// The query gives an object for a role the ontology does not declare.
    #[error("the query gives a {role} object, but the ontology declares no role `{role}`")]
    #[diagnostic(
        code(afford_unknown_query_role),
        url("docs/errors.md#afford_unknown_query_role"),
        help("drop the {role} object from the query")
    )]
    UnknownQueryRole {
        /// The role.
        role: &'static str,
    },

    /// A scene object lists an attribute that is no property of the ontology.
    ///
    /// A [`crate::scene::Scene`] keeps no text to draw the place in: the renderer writes it
    /// before the message (`secc_model::render::human_at`).
    #[error("unknown attribute `{attribute}` at `{}`", path_of(.at))]
    #[diagnostic(
        code(afford_unknown_attribute),
        url("docs/errors.md#afford_unknown_attribute"),
        help("{help}")
    )]
    UnknownAttribute {
        /// Where: the scene file, the attribute's line and column and JSON path.
        at: Box<Loc>,
        /// The attribute.
        attribute: String,
        /// A did-you-mean, or the properties the ontology knows.
        help: String,
    },

    /// The scene's `tools` names a tool kind the ontology does not declare.
    ///
    /// The place as for [`AffordError::UnknownAttribute`].
    #[error("unknown tool `{tool}` at `{}`", path_of(.at))]
    #[diagnostic(
        code(afford_unknown_tool),
        url("docs/errors.md#afford_unknown_tool"),
        help("{help}")
    )]
    UnknownTool {
        /// Where: the scene file, the tool's line and column and JSON path.
        at: Box<Loc>,
        /// The tool as written.
        tool: String,
        /// A did-you-mean, or the tools the ontology knows.
        help: String,
    },

    /// An action id is out of range.
    #[error("the ontology has {count} actions, there is no action {index}")]
    #[diagnostic(
        code(afford_unknown_action),
        url("docs/errors.md#afford_unknown_action"),
        help("look the action up by name")
    )]
    UnknownAction {
        /// The index given.
        index: u32,
        /// How many actions there are.
        count: usize,
    },
}

impl AffordError {
    /// Where in the scene file the cause is, for the two causes that are in it (an unknown
    /// attribute or tool); `None` for the others, whose place the caller knows.
    pub fn at(&self) -> Option<&Loc> {
        match self {
            AffordError::UnknownAttribute { at, .. } | AffordError::UnknownTool { at, .. } => {
                Some(at)
            }
            _ => None,
        }
    }
}

fn path_of(at: &Loc) -> &str {
    at.path.as_deref().unwrap_or_default()
}
