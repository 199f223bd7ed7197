//! Why a plan could not be made, read or written.

/// A plan that cannot be made (no free direction, a collision), or an lwr script that cannot be
/// read.
///
/// A plain enum, not a [`secc_model::loc::Located`]: a plan is made from a scene and a verdict,
/// not read from a file, so the caller gives the place. An lwr script is text without a name:
/// its errors give their line and column as fields ([`PlanError::line_column`]), not in the
/// message.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
#[non_exhaustive]
pub enum PlanError {
    /// The verdict is not "permitted": there is nothing to plan.
    #[error("action `{action}` is not permitted here: {reason}")]
    #[diagnostic(
        code(plan_not_permitted),
        url("docs/errors.md#plan_not_permitted"),
        help("only permitted actions can be planned; `secc afford` says why this one is not")
    )]
    NotPermitted {
        /// The action.
        action: String,
        /// The verdict's reason.
        reason: String,
    },

    /// An object the action uses has no shape or pose in the scene.
    #[error("object `{object}` ({role}) has no shape or pose")]
    #[diagnostic(
        code(plan_no_shape),
        url("docs/errors.md#plan_no_shape"),
        help("give `{object}` a `shape` and a `pose` in the scene file")
    )]
    NoShape {
        /// The object.
        object: String,
        /// The role it plays.
        role: String,
    },

    /// A primitive names a role the binding has no object for.
    #[error("primitive `{primitive}` of `{action}` names role `{role}`, which is not bound")]
    #[diagnostic(
        code(plan_unbound_role),
        url("docs/errors.md#plan_unbound_role"),
        help("bind `{role}` in the query, or fix the action's primitives")
    )]
    UnboundRole {
        /// The action.
        action: String,
        /// The primitive, as the DSL writes it.
        primitive: String,
        /// The role.
        role: String,
    },

    /// The reasoner leaves no direction free to approach or push the object.
    #[error("no free direction to {purpose} `{object}`")]
    #[diagnostic(
        code(plan_no_free_direction),
        url("docs/errors.md#plan_no_free_direction"),
        help("every direction around `{object}` is blocked by its neighbours; clear some room")
    )]
    NoFreeDirection {
        /// The object.
        object: String,
        /// What the direction was for (`approach`, `push`).
        purpose: &'static str,
    },

    /// A motion segment runs into an object, in every direction tried.
    #[error(
        "step {step} `{primitive}`, segment {segment}: the {moving} runs {depth_mm:.1} mm into `{obstacle}` ({tried} direction(s) tried)"
    )]
    #[diagnostic(
        code(plan_collision),
        url("docs/errors.md#plan_collision"),
        help("move `{obstacle}` out of the way, or give the hand more room")
    )]
    Collision {
        /// Index of the primitive in the action (1-based).
        step: usize,
        /// The primitive, as the DSL writes it.
        primitive: String,
        /// Index of the segment within the primitive (1-based).
        segment: usize,
        /// What moves: `hand`, or `held object \`apple\``.
        moving: String,
        /// The object it runs into.
        obstacle: String,
        /// How deep, in mm.
        depth_mm: f64,
        /// How many approach or push directions were tried.
        tried: usize,
    },

    /// A motion that must end in contact never reaches its target.
    #[error("step {step} `{primitive}`: `{object}` never reaches `{target}`")]
    #[diagnostic(
        code(plan_no_contact),
        url("docs/errors.md#plan_no_contact"),
        help("`{target}` is not in line with `{object}` along the motion")
    )]
    NoContact {
        /// Index of the primitive (1-based).
        step: usize,
        /// The primitive.
        primitive: String,
        /// What moves.
        object: String,
        /// What it should reach.
        target: String,
    },

    /// The object is too low for the hand's face: pushing it at the height that keeps the hand
    /// off the support would only graze its top.
    #[error(
        "step {step} `{primitive}`: `{object}` stands {height_mm:.1} mm above `{support}`, and \
         the hand pushes with its lower face {clearance_mm:.1} mm above it: it would graze the top"
    )]
    #[diagnostic(
        code(plan_too_low_to_push),
        url("docs/errors.md#plan_too_low_to_push"),
        help(
            "the face must cover at least {bite_mm:.1} mm of the side; lower the push \
             clearance (it stays above the scene's touching tolerance) or choose an action \
             that grasps `{object}`"
        )
    )]
    TooLowToPush {
        /// Index of the primitive (1-based).
        step: usize,
        /// The primitive.
        primitive: String,
        /// The pushed object.
        object: String,
        /// What it stands on.
        support: String,
        /// Its height over the support's top, mm.
        height_mm: f64,
        /// The hand's lower face over the support's top, mm.
        clearance_mm: f64,
        /// The least height of side the face must cover, mm.
        bite_mm: f64,
    },

    /// A push that keeps the object on its support has no room to move it.
    #[error(
        "step {step} `{primitive}`: `{object}` can move only {room_mm:.1} mm this way before it \
         would leave `{support}`"
    )]
    #[diagnostic(
        code(plan_no_room_to_push),
        url("docs/errors.md#plan_no_room_to_push"),
        help(
            "a push must move `{object}` at least {needed_mm:.0} mm; give it room on \
             `{support}`, or choose an action that takes it off"
        )
    )]
    NoRoomToPush {
        /// Index of the primitive (1-based).
        step: usize,
        /// The primitive.
        primitive: String,
        /// The pushed object.
        object: String,
        /// What it must stay on.
        support: String,
        /// How far it could move, mm.
        room_mm: f64,
        /// The least push, mm.
        needed_mm: f64,
    },

    /// No spot beside an object on its support is free for the held object.
    #[error("no free spot for `{object}` beside `{beside}` on `{support}`")]
    #[diagnostic(
        code(plan_no_place_spot),
        url("docs/errors.md#plan_no_place_spot"),
        help("clear some room around `{beside}` on `{support}`")
    )]
    NoPlaceSpot {
        /// The held object.
        object: String,
        /// The object it goes beside.
        beside: String,
        /// The support it goes on.
        support: String,
    },

    /// Nowhere on top of an object can the held object be set down: its top is too small,
    /// round, or taken.
    #[error("no free spot for `{object}` on top of `{target}`")]
    #[diagnostic(
        code(plan_no_spot_on_top),
        url("docs/errors.md#plan_no_spot_on_top"),
        help(
            "`{object}` must land on `{target}` within its outline, clear of what stands there; clear some room, or choose another secondary"
        )
    )]
    NoSpotOnTop {
        /// The held object.
        object: String,
        /// What it was to be set on.
        target: String,
    },

    /// A primitive needs what an object stands on, and that is the world, which has no shape.
    #[error(
        "`{object}` stands on the world, which the scene gives no shape, so `{primitive}` has nothing to set down on"
    )]
    #[diagnostic(
        code(plan_no_support),
        url("docs/errors.md#plan_no_support"),
        help(
            "add the floor (or what `{object}` stands on) to the scene as an object with a shape, and put `{object}` `on` it"
        )
    )]
    NoSupport {
        /// The object.
        object: String,
        /// The primitive.
        primitive: String,
    },

    /// parry cannot answer a query between two shapes.
    #[error("collision query between `{a}` and `{b}` is not supported")]
    #[diagnostic(
        code(plan_unsupported_shapes),
        url("docs/errors.md#plan_unsupported_shapes"),
        help("use boxes, spheres, cylinders or convex hulls")
    )]
    Unsupported {
        /// One shape's owner.
        a: String,
        /// The other's.
        b: String,
    },

    /// A plan binds a role to an object the scene does not have.
    #[error("the plan binds `{role}` to `{object}`, which the scene does not have")]
    #[diagnostic(
        code(plan_unknown_object),
        url("docs/errors.md#plan_unknown_object"),
        help("verify a plan against the scene it was made for")
    )]
    UnknownObject {
        /// The role.
        role: String,
        /// The object id.
        object: String,
    },

    /// An option is out of range.
    #[error("option `{option}` is {value}, expected {expected}")]
    #[diagnostic(
        code(plan_bad_option),
        url("docs/errors.md#plan_bad_option"),
        help("set `{option}` to {expected}")
    )]
    BadOption {
        /// The option.
        option: &'static str,
        /// Its value, as given.
        value: String,
        /// What it should be.
        expected: &'static str,
    },

    /// The geometric reasoner rejected its input.
    #[error("geometric reasoning failed: {0}")]
    #[diagnostic(
        code(plan_reasoner),
        url("docs/errors.md#plan_reasoner"),
        help("check the scene's shapes and the reasoner configuration")
    )]
    Reasoner(#[from] secc_geometry::GeometryError),

    /// The scene's surfaces could not be sampled for the reasoner.
    #[error("sampling the scene for the reasoner failed: {0}")]
    #[diagnostic(
        code(plan_sampling),
        url("docs/errors.md#plan_sampling"),
        help(
            "the reasoner samples the shapes near the main at 5 mm: check the sizes named above; from Rust, a coarser `spacing` or the contact-cone free directions sample less"
        )
    )]
    Sampling(#[from] crate::scene::SceneError),

    /// An lwr script has something unexpected at a place.
    #[error("expected {expected}, found `{found}`")]
    #[diagnostic(
        code(plan_lwr_syntax),
        url("docs/errors.md#plan_lwr_syntax"),
        help("see the lwr grammar in docs/execution.md")
    )]
    LwrSyntax {
        /// 1-based line.
        line: usize,
        /// 1-based column (characters).
        column: usize,
        /// What the grammar allows there.
        expected: String,
        /// What is there (empty at the end of a line).
        found: String,
    },

    /// An lwr script lacks a header line.
    #[error("the header has no `{field}` line")]
    #[diagnostic(
        code(plan_lwr_header),
        url("docs/errors.md#plan_lwr_header"),
        help("start the script with `lwr 1`, `secc`, `action`, `bind`, `base` and `hand` lines")
    )]
    LwrMissingHeader {
        /// Line where the header should have had it (the first primitive's line).
        line: usize,
        /// The missing keyword.
        field: &'static str,
    },

    /// An lwr primitive names a role no `bind` line binds.
    #[error("role `{role}` is not bound by a `bind` line")]
    #[diagnostic(
        code(plan_lwr_unbound),
        url("docs/errors.md#plan_lwr_unbound"),
        help("add `bind {role} <object>` to the header")
    )]
    LwrUnbound {
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// The role.
        role: String,
    },

    /// An lwr quaternion is not of unit length.
    #[error("quaternion has length {norm}, expected 1")]
    #[diagnostic(
        code(plan_lwr_quaternion),
        url("docs/errors.md#plan_lwr_quaternion"),
        help("write `quat w x y z` with w² + x² + y² + z² = 1")
    )]
    LwrQuaternion {
        /// 1-based line.
        line: usize,
        /// 1-based column of `quat`.
        column: usize,
        /// Its length.
        norm: f64,
    },
}

impl PlanError {
    /// The 1-based line and column in the lwr script of an error reading one; `None` for the
    /// other errors. (A missing header line is placed at the start of the line that should
    /// have followed it.)
    pub fn line_column(&self) -> Option<(usize, usize)> {
        match *self {
            PlanError::LwrSyntax { line, column, .. }
            | PlanError::LwrUnbound { line, column, .. }
            | PlanError::LwrQuaternion { line, column, .. } => Some((line, column)),
            PlanError::LwrMissingHeader { line, .. } => Some((line, 1)),
            _ => None,
        }
    }

    /// Whether the error is in what was given (an option out of range, a scene without shapes,
    /// a plan or script that does not fit the scene) rather than in the action not being
    /// plannable here. The CLI exits 2 for the first, 1 for the second.
    pub fn is_invalid_input(&self) -> bool {
        matches!(
            self,
            PlanError::NoShape { .. }
                | PlanError::UnknownObject { .. }
                | PlanError::BadOption { .. }
                | PlanError::Unsupported { .. }
                | PlanError::LwrSyntax { .. }
                | PlanError::LwrMissingHeader { .. }
                | PlanError::LwrUnbound { .. }
                | PlanError::LwrQuaternion { .. }
        )
    }
}
