//! shadelab draws lighting and shading for computer-graphics teaching.
//!
//! # Pipeline
//!
//! ```text
//! diagram file ──parse──▶ diagram::Diagram ──resolve──▶ Figure        (errors: file:line:col)
//! Figure ──lower (shading)──▶ DisplayList                              (cannot fail)
//! DisplayList ──backend──▶ PNG (tiny-skia) · SVG · PDF · egui
//! ```
//!
//! Dependencies point one way: [`lighting`] and [`geometry`] know nothing of the rest;
//! [`camera`] and [`triangulate`] project and split; [`shading`] lowers a [`Figure`] to
//! a [`display::DisplayList`] using the lighting core; [`raster`] turns display-list
//! surfaces into pixels; [`backend`] modules draw display lists. The lighting core, the
//! display list and the rasterizer are pure: no I/O, no threads, no backend types.
//!
//! # Conventions
//!
//! World and eye space are right-handed with y up; the camera looks down −z in eye space,
//! where all lighting happens (as in the lecture's shaders). Canvas coordinates are in
//! canvas units with the origin at the top-left corner and y down; pixel centres lie at
//! half-integers. Colours are linear values in [0, 1] written without gamma, so a value `c`
//! becomes the byte `round(255·c)`. Angles in files and public APIs are degrees.
//!
//! # Example
//!
//! ```
//! use shadelab::{Figure, Object, geometry, lighting::{Light, Material}};
//! let figure = Figure::new(200.0, 200.0)
//!     .light(Light::point(glam::vec3(3.0, 3.0, 5.0)))
//!     .object(Object::new(geometry::sphere(16, 32)).material(Material::preset("gold").unwrap()));
//! let png = shadelab::backend::png::encode(&figure.display_list(), 1.0).unwrap();
//! assert!(png.starts_with(b"\x89PNG"));
//! ```

#![forbid(unsafe_code)]

#[cfg(feature = "app")]
pub mod app;
pub mod backend;
pub mod camera;
pub mod diagram;
pub mod display;
pub mod explain;
pub mod figure;
pub mod geometry;
mod hash;
pub mod lanes;
pub mod lighting;
pub mod math;
pub mod obj;
pub mod raster;
pub mod shading;
pub mod sheet;
pub mod triangulate;
pub mod workers;

pub use figure::{Figure, Label, Object, Probe, Vector};
pub use sheet::{PlacedPanel, Sheet};
