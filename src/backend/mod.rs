//! Backends: each draws a [`crate::display::DisplayList`] and nothing else.
//!
//! Only this module (and the app) imports tiny-skia or a file-format crate.

pub mod png;
