//! The reasoning as JSON: what `secc reason --format json` prints and `secc report` draws.

use nalgebra::Vector3;
use serde_json::json;

use super::Reasoning;

/// Rounds to 4 decimals (0.1 mm, 0.0001 of a unit vector): stable, readable output.
pub fn round4(x: f64) -> f64 {
    let r = (x * 1e4).round() / 1e4;
    if r == 0.0 { 0.0 } else { r }
}

fn vector(v: &Vector3<f64>) -> serde_json::Value {
    json!([round4(v.x), round4(v.y), round4(v.z)])
}

impl Reasoning {
    /// The reasoning for `main` as JSON: each neighbour (named by `names`, indexed as the
    /// `others` given to [`super::reason`]) with its blocked cluster directions, free fraction
    /// and best free direction (the free one closest to `up`), and the same for all together.
    pub fn to_json(&self, main: &str, names: &[&str], up: &Vector3<f64>) -> serde_json::Value {
        let neighbours: Vec<_> = self
            .neighbours
            .iter()
            .map(|n| {
                let clusters: Vec<_> = n
                    .clusters
                    .iter()
                    .map(|c| json!({"direction": vector(&c.direction), "weight": round4(c.weight)}))
                    .collect();
                json!({
                    "id": names.get(n.index).copied().unwrap_or("?"),
                    "distance": round4(n.distance),
                    "clusters": clusters,
                    "dropped_clusters": n.dropped_clusters,
                    "free_fraction": round4(n.free_fraction()),
                    "best_free": n.best_free(up).map(|d| vector(&d)),
                })
            })
            .collect();
        json!({
            "main": main,
            "up": vector(up),
            "free_fraction": round4(self.free_fraction()),
            "best_free": self.best_free(up).map(|d| vector(&d)),
            "blocked_half_angle_deg": self.blocked_half_angle_deg,
            "neighbours": neighbours,
        })
    }
}
