//! Contact mechanics (paper Sec. 3, MODEL.md §2-§3): the tooth meshing force model and the
//! thin-wall bearing roller model, from which the model's equivalent stiffnesses come.

pub mod mesh;
pub mod rollers;
