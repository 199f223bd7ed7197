//! The geometric reasoner of the paper (§2.3): free and blocked directions around an object.
//!
//! Given the points of a main object A and of other objects B, [`reason`] finds, for every B
//! whose nearest voxel lies within [`ReasonerConfig::radius`] of A, the directions in which A
//! would run into B. Steps (details and definitions in `docs/geometry.md`):
//!
//! 1. [`voxel_downsample`] every object (7.5 mm voxels, as LCCP).
//! 2. The exact [`histogram()`] of all A–B voxel distances (20 bins over `[min, max]`).
//! 3. The *close* voxels of A: those whose distance to the nearest B voxel lies in the bins
//!    strictly below the histogram's first maximum, capped at `min + contact_band`.
//! 4. Their normals by PCA with one outlier refit ([`normals::pca_normal`]; edges and corners
//!    give none), oriented towards B; normals more than 30° off the direction to B are skipped.
//! 5. Spherical k-means on those normals ([`kmeans::spherical_kmeans`], k = 8); clusters within
//!    20° merged, clusters under 5 % of the voxels dropped (both counted in the result).
//! 6. Blocked = union of cones of half-angle `blocked_half_angle_deg` around the cluster
//!    directions (the paper's half-spheres, narrowed a little so noisy normals of a side
//!    neighbour do not block "up"); everything else is free.

mod directions;
mod error;
mod grid;
mod histogram;
mod json;
pub mod kmeans;
pub mod normals;
mod reasoner;
// Seeded random numbers: k-means seeding, RANSAC and cloud sampling in the runtime draw from
// them, so every run is the same.
pub mod rng;
pub mod svg;
/// Synthetic point sets for tests and benchmarks (feature `testkit`): not API.
#[cfg(any(test, feature = "testkit"))]
pub mod synth;
mod voxel;

pub use directions::{Cones, any_perpendicular, fibonacci_lattice};
pub use error::GeometryError;
pub use grid::PointGrid;
/// The all-pairs histogram the exact one is tested and benchmarked against (feature `testkit`).
#[cfg(feature = "testkit")]
pub use histogram::histogram_naive;
pub use histogram::{Histogram, histogram};
pub use json::round4;
pub use reasoner::{
    Cluster, NeighbourReasoning, NormalStats, ReasonerConfig, Reasoning, Surface, reason,
    reason_each,
};
pub use svg::render_svg;
pub use voxel::voxel_downsample;
pub use voxel::voxel_key;
