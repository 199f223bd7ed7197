//! Why an affordance query could not be answered (a verdict, even "denied", is an answer).

/// An ontology the engine cannot use, or a query that does not fit the scene.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
pub enum AffordError {
    /// The ontology lacks a role the engine binds queries to.
    #[error("the ontology declares no role `{role}`")]
    #[diagnostic(
        code(secc::afford::missing_role),
        help("declare `role {role}` in the ontology")
    )]
    MissingRole {
        /// The role name.
        role: String,
    },

    /// An action does not bind the main object.
    #[error("action `{action}` (line {line}) binds no `main`")]
    #[diagnostic(
        code(secc::afford::action_without_main),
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
        code(secc::afford::too_many_roles),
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
        code(secc::afford::role_not_bound),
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
    #[diagnostic(code(secc::afford::unknown_object), help("{help}"))]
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
        code(secc::afford::same_object),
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
        code(secc::afford::unknown_query_role),
        help("drop the {role} object from the query")
    )]
    UnknownQueryRole {
        /// The role.
        role: &'static str,
    },

    /// A scene object lists an attribute that is no property of the ontology.
    #[error("{file}:{line}:{column}: unknown attribute `{attribute}` at `{path}`")]
    #[diagnostic(code(secc::afford::unknown_attribute), help("{help}"))]
    UnknownAttribute {
        /// The scene file.
        file: String,
        /// Line of the attribute.
        line: usize,
        /// Column of the attribute.
        column: usize,
        /// JSON path of the attribute.
        path: String,
        /// The attribute.
        attribute: String,
        /// A did-you-mean, or the properties the ontology knows.
        help: String,
    },

    /// The scene's `tools` names a tool kind the ontology does not declare.
    #[error("{file}:{line}:{column}: unknown tool `{tool}` at `{path}`")]
    #[diagnostic(code(secc::afford::unknown_tool), help("{help}"))]
    UnknownTool {
        /// The scene file.
        file: String,
        /// Line of the tool.
        line: usize,
        /// Column of the tool.
        column: usize,
        /// JSON path of the tool.
        path: String,
        /// The tool as written.
        tool: String,
        /// A did-you-mean, or the tools the ontology knows.
        help: String,
    },

    /// An action id is out of range.
    #[error("the ontology has {count} actions, there is no action {index}")]
    #[diagnostic(code(secc::afford::unknown_action), help("look the action up by name"))]
    UnknownAction {
        /// The index given.
        index: u32,
        /// How many actions there are.
        count: usize,
    },
}
