//! The errors of the geometric reasoner: bad configuration values and unusable points.

/// Why the reasoner refused its input.
///
/// A plain enum: the reasoner reads no file (its points and configuration come from the
/// caller), so the caller gives the place.
#[derive(Debug, Clone, PartialEq, thiserror::Error, miette::Diagnostic)]
#[non_exhaustive]
pub enum GeometryError {
    /// A length, share or angle in the configuration is out of its range.
    #[error("config field `{field}` is `{value}`, expected {expected}")]
    #[diagnostic(
        code(geometry_bad_config),
        url("docs/errors.md#geometry_bad_config"),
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
        code(geometry_non_finite_point),
        url("docs/errors.md#geometry_non_finite_point"),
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
