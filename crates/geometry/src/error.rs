//! The errors of the geometric reasoner: bad configuration values and unusable points.

/// Why the reasoner refused its input.
#[derive(Debug, Clone, PartialEq, thiserror::Error, miette::Diagnostic)]
pub enum GeometryError {
    /// A length, share or angle in the configuration is out of its range.
    #[error("config field `{field}` is `{value}`, expected {expected}")]
    #[diagnostic(
        code(secc::geometry::bad_config),
        help("start from `ReasonerConfig::default()` and change `{field}` to a value in range")
    )]
    BadConfig {
        /// The offending field of `ReasonerConfig`.
        field: &'static str,
        /// Its value.
        value: f64,
        /// The accepted range, in words.
        expected: &'static str,
    },
    /// A point has a NaN or infinite coordinate.
    #[error("point {index} of {object} has a non-finite coordinate `{coords}`")]
    #[diagnostic(
        code(secc::geometry::non_finite_point),
        help("drop invalid (NaN) measurements when loading the cloud, before reasoning")
    )]
    NonFinitePoint {
        /// `main` or `others[i]`.
        object: String,
        /// Index of the point in that object's slice.
        index: usize,
        /// The coordinates as written by `{:?}`.
        coords: String,
    },
}
