//! Layer 3: primitive scripts with numbers, KUKA KRL output, and verification by simulated
//! execution (see `docs/execution.md`).
//!
//! [`plan_in`] turns a permitted verdict into a [`Plan`]: every primitive of the action's
//! template gets TCP poses by the rule of its [`Transform`](secc_model::ontology::Transform), from the
//! free directions of the main (the reasoner of §2.3, behind [`DirectionSource`]) and the bodies'
//! geometry ([`World`]). Every motion segment is swept against the other bodies; a collision
//! makes the planner try the next candidate direction. A plan prints as an lwr script
//! ([`Plan::to_lwr`], read back by [`Plan::from_lwr`]), JSON ([`Plan::to_json`]) or KRL
//! ([`Plan::to_krl`]). [`verify_in`] replays it and compares the SEC it makes with the ontology's.

mod error;
mod free;
mod krl;
mod lwr;
mod model;
mod planner;
mod verify;
mod world;

pub use error::PlanError;
pub use free::{
    CloudReasoner, ContactCones, DirectionSource, FreeDirections, approach_candidates, compass,
    openness, push_candidates,
};
pub use krl::{CellFrame, Gripper, Krl, KrlOptions, abc, from_abc};
pub use lwr::LWR_VERSION;
pub use model::{Bound, Depths, Format, Plan, PlanOptions, Pose, Rendered, Step};
pub use planner::{plan_binding, tool_frame};
pub use verify::{
    Agreement, ObservedRow, SecChange, Verification, VerifyOptions, verify_in, verify_traced,
};
pub use world::World;

use crate::afford::{ActionVerdict, Outcome};
use crate::scene::Scene;
use secc_geometry::ReasonerConfig;
use secc_model::ontology::Ontology;

/// Where the planner's free directions come from.
#[derive(Clone, Debug, PartialEq)]
pub enum Reasoner {
    /// The paper's point-cloud reasoner on the scene's sampled surface cloud.
    Points {
        /// The reasoner's configuration.
        config: ReasonerConfig,
        /// Spacing of the sampled surface points, metres (default 0.005, finer than the
        /// reasoner's 7.5 mm voxels).
        spacing: f64,
        /// Seed of the sampling (default 2018).
        seed: u64,
    },
    /// Cones around contact normals of the exact shapes (fast; for clean convex scenes).
    Contacts(ContactCones),
}

impl Default for Reasoner {
    fn default() -> Self {
        Reasoner::Points {
            config: ReasonerConfig::default(),
            spacing: 0.005,
            seed: 2018,
        }
    }
}

impl Reasoner {
    /// The direction source for a scene (samples its cloud for [`Reasoner::Points`]).
    pub fn source(&self, scene: &Scene) -> Result<Box<dyn DirectionSource>, PlanError> {
        Ok(match self {
            Reasoner::Points {
                config,
                spacing,
                seed,
            } => Box::new(CloudReasoner::from_scene(
                scene,
                *spacing,
                *seed,
                config.clone(),
            )?),
            Reasoner::Contacts(c) => Box::new(*c),
        })
    }
}

/// Plans a permitted verdict in a world; a denied or unknown verdict is an error carrying its
/// reason.
pub fn plan_in(
    world: &World,
    scene: &Scene,
    ontology: &Ontology,
    verdict: &ActionVerdict,
    reasoner: &dyn DirectionSource,
    options: &PlanOptions,
) -> Result<Plan, PlanError> {
    let action = verdict.action();
    match verdict.outcome() {
        Outcome::Permitted { binding } => {
            plan_binding(world, scene, ontology, action, binding, reasoner, options)
        }
        _ => Err(PlanError::NotPermitted {
            action: action.name.to_string(),
            reason: verdict.reason(),
        }),
    }
}

/// Plans a permitted verdict on a shaped scene's own geometry with the default reasoner (the
/// paper's, on clouds sampled from the shapes).
pub fn plan(
    scene: &Scene,
    ontology: &Ontology,
    verdict: &ActionVerdict,
    options: &PlanOptions,
) -> Result<Plan, PlanError> {
    if !matches!(verdict.outcome(), Outcome::Permitted { .. }) {
        // Denied: say so before sampling anything.
        return plan_in(
            &World::new(scene),
            scene,
            ontology,
            verdict,
            &ContactCones::default(),
            options,
        );
    }
    let source = Reasoner::default().source(scene)?;
    // A pushing hand must stay clear of the support by more than the distance at which the
    // scene counts things as touching (15 mm for a scene read from a cloud), or the replay that
    // verifies the plan sees it touch the support.
    let options = PlanOptions {
        push_clearance: options.push_clearance.max(scene.tolerance() + 0.005),
        ..options.clone()
    };
    plan_in(
        &World::from_scene(scene),
        scene,
        ontology,
        verdict,
        &*source,
        &options,
    )
}

/// Replays a plan on a shaped scene's geometry and compares the SEC it makes with the action's:
/// objects touch within the scene's own tolerance (the one its touch graph was derived with),
/// sampled every centimetre, and the hand may not go more than 1 mm into an object the action
/// has no role for (the default [`PlanOptions::penetration`]; see [`verify_with`]).
pub fn verify(
    scene: &Scene,
    ontology: &Ontology,
    action: &secc_model::ontology::Action,
    plan: &Plan,
) -> Result<Verification, PlanError> {
    verify_with(
        scene,
        ontology,
        action,
        plan,
        &VerifyOptions::for_plan(scene, &PlanOptions::default()),
    )
}

/// [`verify`] with the replay's settings, e.g. [`VerifyOptions::for_plan`] for a plan made
/// with other [`PlanOptions`].
pub fn verify_with(
    scene: &Scene,
    ontology: &Ontology,
    action: &secc_model::ontology::Action,
    plan: &Plan,
    options: &VerifyOptions,
) -> Result<Verification, PlanError> {
    verify_in(
        &World::from_scene(scene),
        scene,
        ontology,
        action,
        plan,
        options,
    )
}
