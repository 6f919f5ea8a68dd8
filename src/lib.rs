//! Particles confined by impenetrable walls: the projected gradient flow of Kimura, van Meurs
//! and Yang, "Particle dynamics subject to impenetrable boundaries".
//!
//! The physics (geometry, forces, integrator, initial data, scenes) never touches Rerun; a run
//! reports to an [`observer::Observer`], and [`recording`] turns those reports into a Rerun
//! recording.

pub mod geometry;

/// Points and vectors of the plane.
pub type Vec2 = nalgebra::Vector2<f64>;
pub mod bench;
pub mod catalog;
pub mod compare;
pub mod contact;
pub mod forces;
pub mod initial;
pub mod integrator;
pub mod kernel;
pub mod num;
pub mod observer;
pub mod recording;
pub mod recording_file;
pub mod reproduce;
pub mod scene;
pub mod simulation;
pub mod svg;
pub mod tree;
