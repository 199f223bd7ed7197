//! secc's runtime: from a scene to what a robot may do with an object, and how.
//!
//! [`cloud`] reads point clouds (PCD, PLY) and ROS 2 bags, [`segment`] finds the table and the
//! objects of a raw cloud, [`scene`] builds objects, supports, contacts and the touch graph,
//! [`afford`] matches a scene against an ontology (`secc-model`) for a main object,
//! [`plan`] turns a permitted action into a primitive script and KRL and verifies it, and
//! [`report`] draws all of it on one HTML page. The geometric reasoner is `secc-geometry`.
#![forbid(unsafe_code)]
#![warn(missing_docs)]
// Every runtime error is a cause at its place (`secc_model::loc::Located`), about 150 bytes:
// errors are rare and end the operation, so the size of an `Err` costs nothing worth a box.
#![allow(clippy::result_large_err)]

pub mod afford;
pub mod cloud;
pub mod plan;
pub mod report;
pub mod scene;
pub mod segment;
