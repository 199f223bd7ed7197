//! The plan as data: poses, steps, the binding; options of the planner.

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use secc_model::ontology::Transform;
use secc_model::ontology::text::NamedPrimitive;

/// Positions are kept to the micrometre, so that the printed plan (lwr, KRL in mm with three
/// decimals) reads back bit for bit.
const POSITION_STEP: f64 = 1e6;
/// Quaternion components are kept to 1e-9 (far below what the arm resolves).
const QUATERNION_STEP: f64 = 1e9;

/// A pose of the tool centre point (TCP): position in metres and orientation as a unit
/// quaternion `w x y z`, in the robot base frame. The tool's z axis points from the hand into the
/// object it works on.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// x y z, metres.
    pub pos: [f64; 3],
    /// w x y z, unit length, w ≥ 0.
    pub quat: [f64; 4],
}

fn round(x: f64, step: f64) -> f64 {
    // `+ 0.0` turns -0 into 0, so that printing never shows `-0`.
    (x * step).round() / step + 0.0
}

impl Pose {
    /// The pose of an isometry, rounded (µm, 1e-9) and with the quaternion's sign fixed (w ≥ 0,
    /// else the first non-zero component positive) so that equal rotations print equally.
    pub fn from_isometry(iso: &Isometry3<f64>) -> Pose {
        let t = iso.translation.vector;
        let q = iso.rotation.into_inner();
        let mut c = [q.w, q.i, q.j, q.k];
        let first = c.iter().copied().find(|v| v.abs() > 0.5 / QUATERNION_STEP);
        if first.is_some_and(|v| v < 0.0) {
            c.iter_mut().for_each(|v| *v = -*v);
        }
        Pose {
            pos: [
                round(t.x, POSITION_STEP),
                round(t.y, POSITION_STEP),
                round(t.z, POSITION_STEP),
            ],
            quat: c.map(|v| round(v, QUATERNION_STEP)),
        }
    }

    /// The pose as an isometry (the quaternion renormalised).
    pub fn to_isometry(&self) -> Isometry3<f64> {
        let [w, x, y, z] = self.quat;
        Isometry3::from_parts(
            Translation3::new(self.pos[0], self.pos[1], self.pos[2]),
            UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z)),
        )
    }

    /// The identity pose.
    pub fn identity() -> Pose {
        Pose::from_isometry(&Isometry3::identity())
    }
}

/// One role of the action and the scene object bound to it.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Bound {
    /// The role reference as the DSL writes it: `main`, `support(primary)`.
    pub role: String,
    /// The object's id.
    pub object: String,
}

/// A primitive of the action with its numbers.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "primitive", rename_all = "snake_case")]
pub enum Step {
    /// `move(role, transform)`: the TCP goes through `poses` in order, in straight lines.
    Move {
        /// The role the transform is relative to.
        role: String,
        /// The transform.
        #[serde(with = "transform_name")]
        transform: Transform,
        /// The waypoints (at least one), base frame.
        poses: Vec<Pose>,
    },
    /// `move(home)`: straight up until the hand clears everything, then to the home pose (the
    /// last one).
    Home {
        /// The waypoints, base frame; the last is the home pose.
        poses: Vec<Pose>,
    },
    /// `grasp(role)`: close the gripper on the role's object.
    Grasp {
        /// The role.
        role: String,
    },
    /// `release(role)`: open the gripper.
    Release {
        /// The role.
        role: String,
    },
}

impl Step {
    /// The TCP poses this step moves through (none for grasp and release).
    pub fn poses(&self) -> &[Pose] {
        match self {
            Step::Move { poses, .. } | Step::Home { poses } => poses,
            Step::Grasp { .. } | Step::Release { .. } => &[],
        }
    }

    /// For each pose, whether it is a via pose in free space, which a controller may blend
    /// past: an approach's poses before its last two (the pre-contact and the contact pose),
    /// and a home move's poses before the home pose. The planner sweeps every segment with the
    /// hand at least `clearance` above everything there (see `docs/execution.md`).
    pub fn via(&self) -> Vec<bool> {
        let n = self.poses().len();
        let free = match self {
            Step::Move {
                transform: Transform::Approach,
                ..
            } => n.saturating_sub(2),
            Step::Home { .. } => n.saturating_sub(1),
            _ => 0,
        };
        (0..n).map(|i| i < free).collect()
    }

    /// The primitive as the DSL writes it: `move(main, approach)`, `grasp(main)`.
    pub fn describe(&self) -> String {
        match self {
            Step::Move {
                role, transform, ..
            } => NamedPrimitive::Move {
                role,
                transform: *transform,
            },
            Step::Home { .. } => NamedPrimitive::Home,
            Step::Grasp { role } => NamedPrimitive::Grasp(role),
            Step::Release { role } => NamedPrimitive::Release(role),
        }
        .to_string()
    }
}

mod transform_name {
    use serde::{Deserialize, Deserializer, Serializer, de::Error};

    use secc_model::ontology::Transform;

    pub fn serialize<S: Serializer>(t: &Transform, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(t.keyword())
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Transform, D::Error> {
        let name = String::deserialize(d)?;
        Transform::from_keyword(&name)
            .ok_or_else(|| D::Error::custom(format!("unknown transform `{name}`")))
    }
}

/// An action's primitives with numbers: what the robot executes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    /// The secc version that made it.
    pub secc: String,
    /// The action's identifier (`pick_and_place`).
    pub action: String,
    /// The binding: every role and role support the action uses, with its object.
    pub binding: Vec<Bound>,
    /// The scene-to-base transform the poses were mapped with.
    pub base: Pose,
    /// Half extents of the hand box (metres), in the tool frame; the box lies behind the TCP
    /// (tool z from −2·hz to 0).
    pub hand: [f64; 3],
    /// The steps, one per primitive of the action.
    pub steps: Vec<Step>,
}

impl Plan {
    /// The object bound to a role reference (`main`, `support(primary)`).
    pub fn object(&self, role: &str) -> Option<&str> {
        self.binding
            .iter()
            .find(|b| b.role == role)
            .map(|b| b.object.as_str())
    }

    /// Every TCP pose of the plan, in order.
    pub fn poses(&self) -> impl Iterator<Item = &Pose> {
        self.steps.iter().flat_map(|s| s.poses())
    }

    /// Where the robot is before the first step and after the last: the home pose (the last
    /// pose of the last home step), or for a plan without one its first pose.
    pub fn start(&self) -> Option<&Pose> {
        self.steps
            .iter()
            .rev()
            .find_map(|s| match s {
                Step::Home { poses } => poses.last(),
                _ => None,
            })
            .or_else(|| self.poses().next())
    }

    /// The plan as pretty-printed JSON (fields in declaration order: deterministic).
    pub fn to_json(&self) -> String {
        // Serialising plain structs of strings and finite numbers cannot fail.
        serde_json::to_string_pretty(self).unwrap_or_default() + "\n"
    }
}

/// The output formats of a plan.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Format {
    /// secc's own primitive script ([`Plan::to_lwr`]).
    Lwr,
    /// The plan as JSON ([`Plan::to_json`]).
    Json,
    /// A KUKA KRL `.src` and `.dat` pair ([`Plan::to_krl`]).
    Krl,
}

impl Format {
    /// Every format.
    pub const ALL: [Format; 3] = [Format::Lwr, Format::Json, Format::Krl];

    /// Its name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Format::Lwr => "lwr",
            Format::Json => "json",
            Format::Krl => "krl",
        }
    }

    /// Parses a name.
    pub fn from_name(name: &str) -> Option<Format> {
        Format::ALL.into_iter().find(|f| f.name() == name)
    }
}

/// The planner's knobs. Lengths in metres, angles in degrees, poses in the scene frame unless
/// said otherwise.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanOptions {
    /// Scene frame to robot base frame: every pose of the plan is `base * pose_in_scene`.
    pub base: Isometry3<f64>,
    /// Half extents of the hand box in the tool frame (default 4 × 4 × 6 cm, an 8 × 8 × 12 cm box).
    pub hand: Vector3<f64>,
    /// Distance of the pre-contact pose from the contact pose, and of the retreat (default 0.10).
    pub approach_distance: f64,
    /// Height by which a held object clears everything else when lifted (default 0.05).
    pub clearance: f64,
    /// Minimum lift, however low the neighbours (default 0.05).
    pub lift: f64,
    /// Length of a free push (`push`, `push_away`; default 0.10).
    pub push_distance: f64,
    /// Height of the hand box's lower face above the support while pushing (default 0.01: more
    /// than the scenes' touching tolerance, so that the hand does not touch the support).
    pub push_clearance: f64,
    /// Gap between the placed object and the object it goes beside (default 0.03).
    pub place_gap: f64,
    /// Longest straight step of the swept collision check (default 0.01; at most 0.01).
    pub step: f64,
    /// Penetration below which two shapes count as touching, not colliding (default 0.001).
    pub penetration: f64,
    /// Depth of `strike` (0.005), `press` (0.01), `pierce` (0.02) and `scoop` (0.01) into the object.
    pub depths: Depths,
    /// Length of `stroke` and `scoop` along the surface (default 0.05).
    pub stroke_length: f64,
    /// Radius of the `stir` circle (default 0.02).
    pub stir_radius: f64,
    /// Rotation of `lever`, degrees (default 20).
    pub lever_deg: f64,
    /// Rotation of `tilt`, degrees (default 100).
    pub tilt_deg: f64,
    /// The home pose (scene frame); default: tool down, 0.3 m above the highest object, over the
    /// middle of the scene's bounding box.
    pub home: Option<Isometry3<f64>>,
}

/// How deep the contact primitives go into the object (metres).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Depths {
    /// `strike`.
    pub strike: f64,
    /// `press`.
    pub press: f64,
    /// `pierce`.
    pub pierce: f64,
    /// `scoop`.
    pub scoop: f64,
}

impl Default for PlanOptions {
    fn default() -> Self {
        PlanOptions {
            base: Isometry3::identity(),
            hand: Vector3::new(0.04, 0.04, 0.06),
            approach_distance: 0.10,
            clearance: 0.05,
            lift: 0.05,
            push_distance: 0.10,
            push_clearance: 0.01,
            place_gap: 0.03,
            step: 0.01,
            penetration: 0.001,
            depths: Depths {
                strike: 0.005,
                press: 0.01,
                pierce: 0.02,
                scoop: 0.01,
            },
            stroke_length: 0.05,
            stir_radius: 0.02,
            lever_deg: 20.0,
            tilt_deg: 100.0,
            home: None,
        }
    }
}

impl PlanOptions {
    /// Checks every length is finite and in range.
    pub fn validate(&self) -> Result<(), super::PlanError> {
        let bad = |option, value: f64, expected| super::PlanError::BadOption {
            option,
            value: value.to_string(),
            expected,
        };
        for (option, value) in [
            ("hand.x", self.hand.x),
            ("hand.y", self.hand.y),
            ("hand.z", self.hand.z),
            ("approach_distance", self.approach_distance),
            ("push_distance", self.push_distance),
            ("step", self.step),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(bad(option, value, "a finite length > 0"));
            }
        }
        if self.step > 0.01 {
            return Err(bad("step", self.step, "at most 0.01 (1 cm)"));
        }
        for (option, value) in [
            ("clearance", self.clearance),
            ("lift", self.lift),
            ("push_clearance", self.push_clearance),
            ("place_gap", self.place_gap),
            ("penetration", self.penetration),
            ("depths.strike", self.depths.strike),
            ("depths.press", self.depths.press),
            ("depths.pierce", self.depths.pierce),
            ("depths.scoop", self.depths.scoop),
            ("stroke_length", self.stroke_length),
            ("stir_radius", self.stir_radius),
            ("lever_deg", self.lever_deg),
            ("tilt_deg", self.tilt_deg),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(bad(option, value, "a finite value >= 0"));
            }
        }
        Ok(())
    }
}

/// A plan written in one format: the files to write, each a name and its text.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Rendered {
    /// (file name, text): `name.lwr`, `name.json`, or `name.src` and `name.dat`.
    pub files: Vec<(String, String)>,
}

impl Plan {
    /// The plan in a format; KRL takes its options (program name, speed, gripper outputs), and
    /// its name is the file stem of every format (default `secc_` + the action).
    pub fn render(
        &self,
        format: Format,
        krl: &super::KrlOptions,
    ) -> Result<Rendered, super::PlanError> {
        let program = self.to_krl(krl)?;
        let stem = program.name.clone();
        let files = match format {
            Format::Lwr => vec![(format!("{stem}.lwr"), self.to_lwr())],
            Format::Json => vec![(format!("{stem}.json"), self.to_json())],
            Format::Krl => vec![
                (format!("{stem}.src"), program.src),
                (format!("{stem}.dat"), program.dat),
            ],
        };
        Ok(Rendered { files })
    }
}
