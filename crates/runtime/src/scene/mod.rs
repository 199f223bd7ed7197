//! Scenes: objects, supports and contacts, read from scene files; the touch graph.
//!
//! A scene file (JSON, see `docs/scenes.md`) lists objects, which object rests `on` which (its
//! support: a direction, and a contact), and side contacts (`touches`, symmetric). [`Scene`]
//! validates it, remembers where each object was written (for later diagnostics), and answers
//! the graph queries the affordance engine needs in constant or logarithmic time.
//!
//! Objects may instead carry a [`Shape`] and a pose: supports and contacts are then derived from
//! the geometry (or checked against it), and [`Scene::sample_cloud`] gives their surface points.
//! [`Scene::from_cloud`] builds a scene from a segmented point cloud.

mod contacts;
mod depth;
mod dot;
mod error;
mod from_cloud;
/// Generated scenes for tests and benchmarks (feature `testkit`): not API.
#[cfg(any(test, feature = "testkit"))]
pub mod generate;
mod graph;
mod parse;
mod sample;
mod shape;
mod write;

use std::path::Path;

use nalgebra::{Isometry3, Unit, Vector3};

use parse::Parts;

pub use contacts::SUPPORT_CONE_DEG;
pub use depth::DepthCamera;
pub use error::{SceneError, SceneErrorKind};
pub use from_cloud::CloudOptions;
pub use graph::{Contact, TouchGraph};
/// Gaussian noise on a cloud, seeded (feature `testkit`): not API.
#[cfg(feature = "testkit")]
pub use sample::add_noise;
pub(crate) use sample::check_spacing;
pub use shape::Shape;

/// Contacts are derived between shapes at most this far apart (metres) unless the file sets
/// `tolerance`.
pub const DEFAULT_TOLERANCE: f64 = 0.005;

/// Index of an object in [`Scene::objects`] (file order); also its node index in the graph.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct ObjectIndex(pub u32);

impl ObjectIndex {
    /// The world: what every root (an object resting on nothing, such as a table) stands on.
    /// It is no object of the scene, but [`Scene::ground`] gives it as a root's support and the
    /// graph queries accept it: it touches exactly the roots, and its id is `world`.
    pub const WORLD: ObjectIndex = ObjectIndex(u32::MAX);

    /// The index as a `usize`, for slices.
    pub fn get(self) -> usize {
        self.0 as usize
    }

    /// Whether this is [`ObjectIndex::WORLD`].
    pub fn is_world(self) -> bool {
        self == Self::WORLD
    }
}

/// Where a value was written in the scene file: 1-based line and column (in characters).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Location {
    /// The line.
    pub line: usize,
    /// The column.
    pub column: usize,
}

/// An attribute (a known property, e.g. `liquid`) of an object, with where it was written.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Attribute {
    /// The attribute as written.
    pub name: String,
    /// Where it was written.
    pub at: Location,
}

/// An object of the scene.
#[derive(Clone, Debug, PartialEq)]
pub struct Object {
    /// Its id, unique in the scene.
    pub id: String,
    /// Its display name, if the file gives one.
    pub name: Option<String>,
    /// Its known properties. `Some` means the list is complete (a property absent from it is
    /// known not to hold); `None` means the scene says nothing about this object's properties.
    pub attributes: Option<Vec<Attribute>>,
    /// Its shape in its own frame, if the scene gives geometry.
    pub shape: Option<Shape>,
    /// Where it is: the transform from its frame to the scene's (metres, up along
    /// [`Scene::up`]); given with `shape`.
    pub pose: Option<Isometry3<f64>>,
    /// Where its `{` was written (0:0 for an object made from a cloud segment).
    pub at: Location,
}

impl Object {
    /// What the scene knows about a property of this object: `Some(true)` listed, `Some(false)`
    /// known absent (the object has a list without it), `None` unknown (no list).
    pub fn has(&self, property: &str) -> Option<bool> {
        self.attributes
            .as_ref()
            .map(|list| list.iter().any(|a| a.name == property))
    }
}

/// A validated scene and its touch graph.
#[derive(Clone, Debug)]
pub struct Scene {
    name: String,
    file: String,
    objects: Vec<Object>,
    /// Object indices sorted by id, for binary search.
    by_id: Vec<ObjectIndex>,
    graph: TouchGraph,
    /// The objects resting on nothing, in index order: what the world holds.
    roots: Vec<ObjectIndex>,
    /// The tools the robot has or can reach (the file's `tools`), when the scene says.
    tools: Option<Vec<Attribute>>,
    /// What [`ObjectIndex::WORLD`] is, for `object` and `id`.
    world: Object,
    /// Distance (metres) under which shapes touch.
    tolerance: f64,
    /// The up direction of the scene's frame, unit length.
    up: Vector3<f64>,
}

impl Scene {
    /// Reads and validates a scene file.
    pub fn from_path(path: &Path) -> Result<Scene, SceneError> {
        let file = path.display().to_string();
        let text =
            secc_model::limits::read_json(path, secc_model::limits::SCENE).map_err(|source| {
                SceneError::new(
                    SceneErrorKind::Io { source },
                    secc_model::loc::Loc::file(&file),
                )
            })?;
        Scene::from_json_str(&text, &file)
    }

    /// Validates a scene given as JSON text; `file_name` is used in error messages.
    pub fn from_json_str(src: &str, file_name: &str) -> Result<Scene, SceneError> {
        Ok(Scene::assemble(parse::parse(src, file_name)?, file_name))
    }

    /// A scene from a segmented cloud: one object per label (ids from `names`, `label_<n>` for
    /// labels without a name), supports and contacts from the voxels (see [`CloudOptions`] and
    /// `docs/scenes.md`). Errors: bad options, a named or present label without finite points,
    /// two names that make the same id, points and labels of different lengths.
    pub fn from_cloud(
        cloud: &crate::cloud::LabelledCloud,
        names: &crate::cloud::LabelNames,
        options: &CloudOptions,
    ) -> Result<Scene, SceneError> {
        from_cloud::from_cloud(cloud, names, options)
    }

    /// What the depth camera `camera` sees of the shaped objects: an occluded single view in
    /// the camera's frame (+z depth, +y down), labelled object index + 1, rays that hit nothing
    /// counted in `skipped_non_finite`. A synthetic Kinect for tests and benchmarks.
    pub fn render_depth(
        &self,
        camera: &DepthCamera,
    ) -> Result<crate::cloud::LabelledCloud, SceneError> {
        depth::render_depth(self, camera)
    }

    /// A scene from validated parts.
    fn assemble(parts: Parts, file_name: &str) -> Scene {
        let mut by_id: Vec<ObjectIndex> =
            (0..parts.objects.len() as u32).map(ObjectIndex).collect();
        by_id.sort_unstable_by(|&a, &b| parts.objects[a.get()].id.cmp(&parts.objects[b.get()].id));
        let roots = (0..parts.objects.len() as u32)
            .map(ObjectIndex)
            .filter(|o| parts.supports[o.get()].is_none())
            .collect();
        Scene {
            by_id,
            roots,
            tools: parts.tools,
            world: Object {
                id: "world".into(),
                name: Some("the world".into()),
                // Fully described: the world is no container, no liquid, nothing.
                attributes: Some(Vec::new()),
                shape: None,
                pose: None,
                at: Location { line: 0, column: 0 },
            },
            graph: TouchGraph::new(parts.objects.len(), &parts.supports, &parts.contacts),
            name: parts.name,
            tolerance: parts.tolerance,
            up: parts.up,
            file: file_name.to_string(),
            objects: parts.objects,
        }
    }

    /// The scene's name (its `name` field).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The file it was read from, as given.
    pub fn file(&self) -> &str {
        &self.file
    }

    /// How many objects it has.
    pub fn len(&self) -> usize {
        self.objects.len()
    }

    /// Whether it has no objects.
    pub fn is_empty(&self) -> bool {
        self.objects.is_empty()
    }

    /// Its objects, in file order.
    pub fn objects(&self) -> &[Object] {
        &self.objects
    }

    /// Every object index, in file order.
    pub fn indices(&self) -> impl ExactSizeIterator<Item = ObjectIndex> + use<> {
        // Object counts are checked to fit u32 when parsing.
        (0..self.objects.len() as u32).map(ObjectIndex)
    }

    /// An object by index ([`ObjectIndex::WORLD`] is an object `world` with no attributes and
    /// no geometry).
    pub fn object(&self, object: ObjectIndex) -> &Object {
        if object.is_world() {
            return &self.world;
        }
        &self.objects[object.get()]
    }

    /// An object's id (`world` for [`ObjectIndex::WORLD`]).
    pub fn id(&self, object: ObjectIndex) -> &str {
        &self.object(object).id
    }

    /// An object by id (logarithmic).
    pub fn index(&self, id: &str) -> Option<ObjectIndex> {
        self.by_id
            .binary_search_by(|&o| self.objects[o.get()].id.as_str().cmp(id))
            .ok()
            .map(|i| self.by_id[i])
    }

    /// The object `object` rests on, if any (a root rests on nothing; see [`Scene::ground`]).
    pub fn support_of(&self, object: ObjectIndex) -> Option<ObjectIndex> {
        if object.is_world() {
            return None;
        }
        self.graph.support_of(object)
    }

    /// The tools the robot has or can reach, with where the scene file lists them; `None` when
    /// the scene does not say (the paper's assumption: the robot holds what an action needs).
    pub fn tools(&self) -> Option<&[Attribute]> {
        self.tools.as_deref()
    }

    /// What `object` stands on: its support, or [`ObjectIndex::WORLD`] for a root; `None` only
    /// for the world itself.
    pub fn ground(&self, object: ObjectIndex) -> Option<ObjectIndex> {
        if object.is_world() {
            return None;
        }
        Some(self.graph.support_of(object).unwrap_or(ObjectIndex::WORLD))
    }

    /// Whether `object` rests on nothing (so on the world).
    pub fn is_root(&self, object: ObjectIndex) -> bool {
        !object.is_world() && self.graph.support_of(object).is_none()
    }

    /// The objects resting on `object`, in index order (the roots for the world).
    pub fn resting_on(&self, object: ObjectIndex) -> &[ObjectIndex] {
        if object.is_world() {
            return &self.roots;
        }
        self.graph.resting_on(object)
    }

    /// Whether two objects touch (a support or a side contact); the world touches the roots.
    pub fn touching(&self, a: ObjectIndex, b: ObjectIndex) -> bool {
        match (a.is_world(), b.is_world()) {
            (true, true) => false,
            (true, false) => self.is_root(b),
            (false, true) => self.is_root(a),
            (false, false) => self.graph.touching(a, b),
        }
    }

    /// The objects touching `object` sideways: neither its support nor resting on it, in index
    /// order (none for the world).
    pub fn side_contacts(&self, object: ObjectIndex) -> &[ObjectIndex] {
        if object.is_world() {
            return &[];
        }
        self.graph.side_contacts(object)
    }

    /// The objects touching `object` (supports, objects resting on it, side contacts), in index
    /// order; the roots for the world. A root's list does not name the world.
    pub fn neighbours(&self, object: ObjectIndex) -> &[ObjectIndex] {
        if object.is_world() {
            return &self.roots;
        }
        self.graph.neighbours(object)
    }

    /// An object's shape and pose, if the scene gives geometry (the world has none).
    pub fn geometry(&self, object: ObjectIndex) -> Option<(&Shape, &Isometry3<f64>)> {
        let o = self.object(object);
        o.shape.as_ref().zip(o.pose.as_ref())
    }

    /// Whether every object has a shape and a pose (and there is at least one object): then the
    /// touch graph was derived from, or checked against, the shapes.
    pub fn has_geometry(&self) -> bool {
        !self.objects.is_empty() && self.indices().all(|o| self.geometry(o).is_some())
    }

    /// The distance (metres) within which two shapes touch: the file's `tolerance`, else
    /// [`DEFAULT_TOLERANCE`].
    pub fn tolerance(&self) -> f64 {
        self.tolerance
    }

    /// The up direction of the scene's frame: the file's `up` (normalised), the cloud's
    /// [`CloudOptions::up`], else +z. Supports lie below what they hold along it.
    pub fn up(&self) -> Unit<Vector3<f64>> {
        // Stored normalised by the parser and by `from_cloud`.
        Unit::new_unchecked(self.up)
    }

    /// This scene turned about the origin so that its up is +z, and the turn (from this scene's
    /// frame to the new one). Poses turn with it; the touch graph, ids and tolerance stay. For
    /// consumers that work along z, such as the planner; an up of +z gives the scene unchanged
    /// and the identity.
    pub fn leveled(&self) -> (Scene, nalgebra::UnitQuaternion<f64>) {
        use nalgebra::UnitQuaternion;
        let turn = UnitQuaternion::rotation_between(&self.up, &Vector3::z())
            // Up is -z: half a turn about x.
            .unwrap_or_else(|| {
                UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
            });
        let mut scene = self.clone();
        if turn.angle() == 0.0 {
            return (scene, UnitQuaternion::identity());
        }
        for object in &mut scene.objects {
            if let Some(pose) = &mut object.pose {
                *pose = Isometry3::from_parts(
                    (turn * pose.translation.vector).into(),
                    turn * pose.rotation,
                );
            }
        }
        scene.up = Vector3::z();
        (scene, turn)
    }

    /// Surface points of every shaped object, labelled with the object's index + 1 (label 0 is
    /// left for "unsegmented"): one random point per surface cell of about `spacing` × `spacing`
    /// metres (stratified sampling), drawn from `seed`. Same scene, spacing and seed: the same
    /// cloud, bit for bit. Objects without geometry contribute no points.
    pub fn sample_cloud(
        &self,
        spacing: f64,
        seed: u64,
    ) -> Result<crate::cloud::LabelledCloud, SceneError> {
        sample::sample_cloud(self, spacing, seed)
    }

    /// [`Scene::sample_cloud`] for reasoning about `main`: `main` whole, every other object only
    /// inside `main`'s bounding box grown by `margin` metres. Those points are exactly the ones
    /// `sample_cloud` gives there, so a reasoner that looks no farther than `margin` from the
    /// main sees the same cloud, however large the table under it.
    pub fn sample_cloud_near(
        &self,
        main: ObjectIndex,
        margin: f64,
        spacing: f64,
        seed: u64,
    ) -> Result<crate::cloud::LabelledCloud, SceneError> {
        sample::sample_cloud_near(self, main, margin, spacing, seed)
    }

    /// The touch graph.
    pub fn graph(&self) -> &TouchGraph {
        &self.graph
    }

    /// The scene in Graphviz DOT, written by us so that it is stable across petgraph releases:
    /// nodes sorted by id, supports as bold arrows from an object to its support, side contacts
    /// as plain edges, all sorted (see `docs/scenes.md`).
    pub fn to_dot(&self) -> String {
        dot::to_dot(self)
    }

    /// The scene as a scene file, which [`Scene::from_json_str`] reads back into the same touch
    /// graph: `name`, `up`, `tolerance`, every object (in scene order) with its `on`, its
    /// `attributes` when listed and its `shape` and `pose` when it has geometry, and every side
    /// contact in `touches`. Deterministic: fixed field order, sorted contacts, numbers rounded to
    /// a micrometre, 2-space indent (see `docs/scenes.md`).
    pub fn to_scene_json(&self) -> String {
        write::to_scene_json(self)
    }
}
