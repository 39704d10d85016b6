//! # shape-terra
//!
//! Mechanical feature recognition on triangle meshes from a persistent heat signature, after
//! Harik, Shi and Baek, *Shape Terra*. Given a mesh of a machined part it finds protrusions
//! (bosses, pads) and pockets (holes, pockets, slots) with their direction, height or depth and
//! cross-section.
//!
//! Data flows one way, one module a stage:
//! mesh ([`io`], [`mesh`]) -> operator ([`laplacian`]) -> spectrum ([`spectrum`]) -> heat
//! retention ([`heat`]) -> clusters -> features -> report.
#![warn(missing_docs)]

pub mod features;
pub mod ffi;
pub mod filtering;
pub mod geom;
pub mod heat;
pub mod index;
pub mod io;
pub mod laplacian;
pub mod mesh;
pub mod params;
pub mod persistence;
pub mod pipeline;
pub mod report;
pub mod similar;
pub mod spectrum;

pub use io::{ReadError, read_mesh};
pub use mesh::Mesh;
pub use pipeline::{Error, Params, Progress, recognize, recognize_file};
pub use report::Report;
